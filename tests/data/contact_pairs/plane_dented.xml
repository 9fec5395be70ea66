<!-- Collider cross-check scene: plane : dented (tests/crosscheck_colliders.rs sets the poses) -->
<mujoco model="plane_dented">
  <compiler meshdir="../contact_meshes"/>
  <option><flag gravity="disable"/></option>
  <asset>
    <mesh name="dented38" file="dented38.obj" scale="1.2 0.9 1.1"/>
  </asset>
  <worldbody>
    <geom name="g1" type="plane" size="0 0 0.01" euler="0.2 -0.1 0"/>
    <body name="b2" pos="0 0 0.1"><freejoint/><geom name="g2" type="mesh" mesh="dented38"/></body>
  </worldbody>
</mujoco>
