<mujoco model="bad">
  <worldbody>
    <body name="b">
      <inertial pos="0 0 0" mass="-1" diaginertia="1 1 1"/>
    </body>
  </worldbody>
</mujoco>
