<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" friction="1 -0.1"/>
    </body>
  </worldbody>
</mujoco>
