<mujoco model="bad">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="b">
      <freejoint/>
      <geom name="ball" size="0.1"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="world" body2="c"/>
  </contact>
</mujoco>
