<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint range="1 -1"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
