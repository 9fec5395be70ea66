<mujoco model="bad">
  <compiler eulerseq="xyw"/>
</mujoco>
