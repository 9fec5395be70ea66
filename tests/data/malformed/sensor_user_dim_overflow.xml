<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <sensor>
    <user dim="2000000000"/>
  </sensor>
</mujoco>
