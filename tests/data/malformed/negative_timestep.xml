<mujoco model="bad">
  <option timestep="-0.01"/>
</mujoco>
