<!-- inertia="convex": a non-convex L-shaped mesh (scaled, mirrored, re-framed) and Franka Panda meshes from the
     shared Menagerie folder; tests/crosscheck_convex.rs compares the compiled bodies and M with MuJoCo 4.0.1 -->
<mujoco model="convex">
  <asset>
    <mesh name="l" file="l_shape.obj" inertia="convex"/>
    <mesh name="l_mirror" file="l_shape.obj" inertia="convex"
          scale="-1 0.7 1.3" refpos="0.05 0.1 0" refquat="0.9 0.1 0.3 -0.2"/>
    <mesh name="l_exact" file="l_shape.obj" inertia="exact"/>
    <mesh name="link1" file="../../../../shared/assets/menagerie_models/franka_emika_panda/assets/link1.stl" inertia="convex"/>
    <mesh name="link3" file="../../../../shared/assets/menagerie_models/franka_emika_panda/assets/link3_0.obj" inertia="convex"/>
    <mesh name="hand" file="../../../../shared/assets/menagerie_models/franka_emika_panda/assets/hand.stl" inertia="convex"/>
  </asset>
  <worldbody>
    <body name="a" pos="0 0 1">
      <joint name="a" type="hinge" axis="0 1 0"/>
      <geom type="mesh" mesh="l" density="800"/>
      <body name="b" pos="0.2 0 0">
        <joint name="b" type="hinge" axis="1 0 0"/>
        <geom type="mesh" mesh="l_mirror" pos="0.01 0.02 0" euler="10 20 30"/>
        <geom type="mesh" mesh="l_exact" pos="0 0 0.1"/>
        <body name="c" pos="0 0.2 0">
          <joint name="c" type="slide" axis="0 0 1"/>
          <geom type="mesh" mesh="link1"/>
          <geom type="mesh" mesh="link3" pos="0 0 0.1" mass="0.5"/>
        </body>
      </body>
    </body>
    <body name="free" pos="0 0 2">
      <freejoint/>
      <geom type="mesh" mesh="hand"/>
    </body>
  </worldbody>
</mujoco>
