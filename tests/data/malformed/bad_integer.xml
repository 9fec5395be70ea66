<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" contype="1.5"/>
    </body>
  </worldbody>
</mujoco>
