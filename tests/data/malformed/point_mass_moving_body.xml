<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint/>
      <inertial pos="0 0 0" mass="1" diaginertia="0 0 0"/>
    </body>
  </worldbody>
</mujoco>
