<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <equality>
    <connect body1="nope" anchor="0 0 0"/>
  </equality>
</mujoco>
