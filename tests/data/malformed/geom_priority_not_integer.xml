<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" priority="0.5"/>
    </body>
  </worldbody>
</mujoco>
