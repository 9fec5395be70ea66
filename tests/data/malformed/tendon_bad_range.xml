<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <tendon>
    <fixed name="t" range="0.5 -0.5">
      <joint joint="j" coef="1"/>
    </fixed>
  </tendon>
</mujoco>
