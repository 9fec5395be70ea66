<mujoco model="bad">
  <default>
    <general dyntype="integrator"/>
  </default>
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <general joint="j"/>
  </actuator>
</mujoco>
