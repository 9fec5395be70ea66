<!-- Mesh inertia through MuJoCo 4.0.1's principal-axes iteration (mjuu_eig3 with the mesh's relative tolerance 1e-7):
     bodies whose inertia comes from visual STL meshes (default density 1000, no <inertial>), sheared boxes with a
     closed-form inertia (make_meshes.py). tests_mesh.rs checks the closed forms without MuJoCo;
     tests/crosscheck_mesh_inertia.rs compares the compiled bodies, mesh frames and M with MuJoCo 4.0.1. -->
<mujoco model="mesh_inertia">
  <default>
    <geom type="mesh" contype="0" conaffinity="0" group="2"/>
  </default>
  <asset>
    <!-- |Ixy| 5.7e-8 of Izz: MuJoCo keeps the file's axes, Ixy dropped -->
    <mesh name="keeps_axes" file="sheared_box_2e-23.stl" scale="0.03125 0.03125 0.03125"/>
    <!-- 4 mm and 1 mm: Ixy 4.7e-4 of Izz but tiny in kg m^2; MuJoCo diagonalises the tensor -->
    <mesh name="tiny" file="sheared_box_2e-10.stl" scale="0.00390625 0.00390625 0.00390625"/>
    <mesh name="tiny_mm" file="sheared_box_2e-10.stl" scale="0.001 0.001 0.001"/>
    <!-- Ixx - Iyy and |Ixy| 1.2e-7 of Izz: just diagonalised, the frame turned about 45 degrees -->
    <mesh name="near_square" file="near_square_sheared_box.stl" scale="0.01 0.01 0.01"/>
    <!-- an irregular triangle soup, also mirrored -->
    <mesh name="jittered" file="jittered_box.stl" scale="0.01 0.01 0.01"/>
    <mesh name="jittered_mirror" file="jittered_box.stl" scale="0.01 -0.012 0.009"/>
  </asset>
  <worldbody>
    <body name="keeps_axes">
      <joint name="keeps_axes" axis="0.3 0.5 0.8"/>
      <geom mesh="keeps_axes"/>
    </body>
    <body name="tiny">
      <joint name="tiny" axis="0.3 0.5 0.8"/>
      <geom mesh="tiny"/>
    </body>
    <body name="tiny_mm">
      <joint name="tiny_mm" axis="0.3 0.5 0.8"/>
      <geom mesh="tiny_mm"/>
    </body>
    <body name="near_square">
      <joint name="near_square" axis="0.3 0.5 0.8"/>
      <geom mesh="near_square"/>
    </body>
    <!-- a chain: the thumb of a hand, its links' inertia from their meshes -->
    <body name="thumb_base" pos="0.02 0.01 0" euler="10 20 30">
      <joint name="thumb_base" axis="0 0 1"/>
      <geom mesh="jittered" pos="0.005 0 0"/>
      <body name="thumb_proximal" pos="0.02 0 0.005">
        <joint name="thumb_proximal" axis="0 1 0"/>
        <geom mesh="tiny" pos="0.01 0 0" euler="0 0 15"/>
        <body name="thumb_distal" pos="0.02 0 0">
          <joint name="thumb_distal" axis="0 1 0"/>
          <geom mesh="jittered_mirror" pos="0.01 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
