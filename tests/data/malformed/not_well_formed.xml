<mujoco>
  <worldbody>
</mujoco>
