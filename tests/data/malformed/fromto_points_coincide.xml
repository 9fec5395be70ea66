<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom type="capsule" size="0.1" fromto="0 0 0 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
