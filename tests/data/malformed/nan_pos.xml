<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" pos="0 nan 0"/>
    </body>
  </worldbody>
</mujoco>
