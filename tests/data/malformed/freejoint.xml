<mujoco model="bad">
  <worldbody>
    <body name="b">
      <freejoint/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
