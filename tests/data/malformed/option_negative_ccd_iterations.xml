<mujoco model="bad">
  <option ccd_iterations="-5"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
