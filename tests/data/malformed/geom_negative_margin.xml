<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" margin="-0.01"/>
    </body>
  </worldbody>
</mujoco>
