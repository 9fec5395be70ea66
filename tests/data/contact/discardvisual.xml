<!-- compiler discardvisual drops visual geoms (contype = conaffinity = 0) but keeps one a pair names. -->
<mujoco model="discardvisual">
  <compiler discardvisual="true"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="a" pos="0 0 0.2">
      <freejoint/>
      <geom name="ga" size="0.05"/>
      <geom name="sensor_skin" size="0.06" contype="0" conaffinity="0" friction="0.3" margin="0.01"/>
      <geom name="decor" size="0.07" contype="0" conaffinity="0"/>
    </body>
    <body name="b" pos="0.3 0 0.2">
      <freejoint/>
      <geom name="gb" size="0.05"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="gb" geom2="sensor_skin" margin="0.02"/>
  </contact>
</mujoco>
