<mujoco model="bad">
  <worldbody>
    <site name="s" fromto="0 0 0 1 0 0"/>
  </worldbody>
</mujoco>
