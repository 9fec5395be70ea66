<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom type="mesh" mesh="nope"/>
    </body>
  </worldbody>
</mujoco>
