<mujoco>
  <option density="1.2"/>
  <worldbody>
    <body><joint/><geom size="0.1" fluidshape="ellipsoid"/></body>
  </worldbody>
</mujoco>
