<mujoco model="bad">
  <default>
    <joint damping="-1"/>
  </default>
  <worldbody>
    <body name="b">
      <joint/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
