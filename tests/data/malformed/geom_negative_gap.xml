<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" gap="-0.001"/>
    </body>
  </worldbody>
</mujoco>
