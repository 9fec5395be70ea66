<mujoco model="bad">
  <compiler angle="grad"/>
</mujoco>
