<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" friction="1 0.005 0.0001 1"/>
    </body>
  </worldbody>
</mujoco>
