<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <equality>
    <joint polycoef="0 1 0 0 0"/>
  </equality>
</mujoco>
