<mujoco model="bad">
  <worldbody>
    <body name="b">
      <freejoint damping="1"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
