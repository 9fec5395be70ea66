<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" class="nope"/>
    </body>
  </worldbody>
</mujoco>
