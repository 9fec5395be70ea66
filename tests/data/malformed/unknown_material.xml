<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" material="nope"/>
    </body>
  </worldbody>
</mujoco>
