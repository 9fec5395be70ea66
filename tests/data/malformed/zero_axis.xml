<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint axis="0 0 0"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
