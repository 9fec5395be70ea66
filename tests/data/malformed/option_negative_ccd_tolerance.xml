<mujoco model="bad">
  <option ccd_tolerance="-1e-6"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
