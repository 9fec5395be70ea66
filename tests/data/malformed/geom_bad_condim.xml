<mujoco model="bad">
  <worldbody>
    <body name="b">
      <geom size="0.1" condim="2"/>
    </body>
  </worldbody>
</mujoco>
