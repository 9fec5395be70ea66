<mujoco model="bad">
  <option cone="conic"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
