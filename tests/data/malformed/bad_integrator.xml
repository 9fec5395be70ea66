<mujoco model="bad">
  <option integrator="Verlet"/>
</mujoco>
