<!-- Collider cross-check scene: capsule : ellipsoid (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="capsule_ellipsoid">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <worldbody>
    <body name="b1"><freejoint/><geom name="g1" type="capsule" size="0.04 0.06"/></body>
    <body name="b2" pos="0.2 0 0"><freejoint/><geom name="g2" type="ellipsoid" size="0.06 0.04 0.03"/></body>
  </worldbody>
</mujoco>
