<mujoco model="bad">
  <worldbody>
    <body name="b">
      <inertial pos="0 0 0" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
