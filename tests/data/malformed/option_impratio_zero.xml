<mujoco model="bad">
  <option impratio="0"/>
  <worldbody>
    <geom size="0.1"/>
  </worldbody>
</mujoco>
