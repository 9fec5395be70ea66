<mujoco model="bad">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="b">
      <freejoint/>
      <geom name="ball" size="0.1"/>
    </body>
  </worldbody>
  <contact>
    <pair name="p" geom1="ball" geom2="floor"/><pair name="p" geom1="floor" geom2="ball"/>
  </contact>
</mujoco>
