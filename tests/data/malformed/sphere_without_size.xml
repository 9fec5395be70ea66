<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom type="sphere"/>
    </body>
  </worldbody>
</mujoco>
