<mujoco>
  <compiler meshdir="../contact_meshes"/>
  <asset>
    <mesh name="flat" file="flat_square.obj" inertia="shell"/>
  </asset>
  <worldbody>
    <body>
      <freejoint/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <geom type="mesh" mesh="flat"/>
    </body>
  </worldbody>
</mujoco>
