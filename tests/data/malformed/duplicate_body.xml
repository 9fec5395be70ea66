<mujoco model="bad">
  <worldbody>
    <body name="b"/>
    <body name="b"/>
  </worldbody>
</mujoco>
