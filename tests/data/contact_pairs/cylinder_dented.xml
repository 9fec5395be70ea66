<!-- Collider cross-check scene: cylinder : dented (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="cylinder_dented">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <asset>
    <mesh name="dented38" file="dented38.obj" scale="1.2 0.9 1.1"/>
  </asset>
  <worldbody>
    <body name="b1"><freejoint/><geom name="g1" type="cylinder" size="0.05 0.04"/></body>
    <body name="b2" pos="0.2 0 0"><freejoint/><geom name="g2" type="mesh" mesh="dented38"/></body>
  </worldbody>
</mujoco>
