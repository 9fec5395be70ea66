<!-- Collider cross-check scene: plane : ellipsoid (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="plane_ellipsoid">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <worldbody>
    <geom name="g1" type="plane" size="0 0 0.01" euler="0.2 -0.1 0"/>
    <body name="b2" pos="0 0 0.1"><freejoint/><geom name="g2" type="ellipsoid" size="0.06 0.04 0.03"/></body>
  </worldbody>
</mujoco>
