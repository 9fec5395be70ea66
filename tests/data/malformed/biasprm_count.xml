<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <general joint="j" biastype="affine" biasprm="1 2 3 4 5 6 7 8 9 10 11"/>
  </actuator>
</mujoco>
