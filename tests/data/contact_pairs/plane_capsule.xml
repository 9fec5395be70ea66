<!-- Collider cross-check scene: plane : capsule (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="plane_capsule">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <worldbody>
    <geom name="g1" type="plane" size="0 0 0.01" euler="0.2 -0.1 0"/>
    <body name="b2" pos="0 0 0.1"><freejoint/><geom name="g2" type="capsule" size="0.04 0.06"/></body>
  </worldbody>
</mujoco>
