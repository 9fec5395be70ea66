<mujoco model="bad">
  <worldbody>
    <body name="b">
      <freejoint/>
      <joint name="extra"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
