<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" pos="1 2"/>
    </body>
  </worldbody>
</mujoco>
