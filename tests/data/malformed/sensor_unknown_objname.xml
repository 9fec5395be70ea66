<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom name="g" size="0.1"/>
      <site name="s"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="m" joint="j"/>
  </actuator>
  <sensor>
    <framepos objtype="geom" objname="nope"/>
  </sensor>
</mujoco>
