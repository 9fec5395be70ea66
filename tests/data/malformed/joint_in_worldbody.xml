<mujoco model="bad">
  <worldbody>
    <joint name="j"/>
  </worldbody>
</mujoco>
