<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <equality>
    <connect body1="b"/>
  </equality>
</mujoco>
