<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint type="hinged"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
