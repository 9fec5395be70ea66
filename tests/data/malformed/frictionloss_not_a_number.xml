<mujoco model="friction loss that is not a number">
  <worldbody>
    <body><joint name="a" frictionloss="much"/><geom size=".1"/></body>
  </worldbody>
</mujoco>
