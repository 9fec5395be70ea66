<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint type="ball" range="-30 60"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
