<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" quat="1 0 0 0" euler="0 0 1"/>
    </body>
  </worldbody>
</mujoco>
