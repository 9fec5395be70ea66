<mujoco model="bad">
  <option o_friction="1 1 0.005 0.0001 0.0001 1"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
