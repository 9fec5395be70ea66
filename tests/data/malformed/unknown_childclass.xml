<mujoco model="bad">
  <worldbody>
    <body name="b" childclass="nope">
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
