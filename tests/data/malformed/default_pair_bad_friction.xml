<mujoco model="bad">
  <default>
    <pair friction="inf"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="b">
      <freejoint/>
      <geom name="ball" size="0.1"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="ball" geom2="floor"/>
  </contact>
</mujoco>
