<mujoco model="bad">
  <compiler autolimits="yes"/>
</mujoco>
