<mujoco model="bad">
  <option o_margin="-0.001"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
