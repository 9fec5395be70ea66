<!-- Collider cross-check scene: sphere : box (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="sphere_box">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <worldbody>
    <body name="b1"><freejoint/><geom name="g1" type="sphere" size="0.05"/></body>
    <body name="b2" pos="0.2 0 0"><freejoint/><geom name="g2" type="box" size="0.05 0.04 0.03"/></body>
  </worldbody>
</mujoco>
