<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint type="ball"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
