<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" quat="0 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
