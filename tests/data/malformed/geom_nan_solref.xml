<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" solref="nan 1"/>
    </body>
  </worldbody>
</mujoco>
