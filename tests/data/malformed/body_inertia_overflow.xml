<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.001" pos="1e200 0 0"/>
      <geom size="0.001" pos="-1e200 0 0"/>
    </body>
  </worldbody>
</mujoco>
