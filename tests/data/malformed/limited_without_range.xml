<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint limited="true"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
</mujoco>
