<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="1e300"/>
    </body>
  </worldbody>
</mujoco>
