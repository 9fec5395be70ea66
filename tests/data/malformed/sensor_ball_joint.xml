<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="ball" type="ball"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <sensor>
    <jointvel joint="ball"/>
  </sensor>
</mujoco>
