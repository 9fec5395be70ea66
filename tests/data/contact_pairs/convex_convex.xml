<!-- Collider cross-check scene: convex : convex (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="convex_convex">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <asset>
    <mesh name="convex14" file="convex14.obj"/>
  </asset>
  <worldbody>
    <body name="b1"><freejoint/><geom name="g1" type="mesh" mesh="convex14"/></body>
    <body name="b2" pos="0.2 0 0"><freejoint/><geom name="g2" type="mesh" mesh="convex14"/></body>
  </worldbody>
</mujoco>
