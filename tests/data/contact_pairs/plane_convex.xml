<!-- Collider cross-check scene: plane : convex (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="plane_convex">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <asset>
    <mesh name="convex14" file="convex14.obj"/>
  </asset>
  <worldbody>
    <geom name="g1" type="plane" size="0 0 0.01" euler="0.2 -0.1 0"/>
    <body name="b2" pos="0 0 0.1"><freejoint/><geom name="g2" type="mesh" mesh="convex14"/></body>
  </worldbody>
</mujoco>
