<!-- A free-floating box beside a chain of ball, hinge and ball joints hanging from the world: quaternion
     positions (nq = 16 ≠ nv = 14), springs and dampers on ball joints, gravity on, contacts off.
     tests/crosscheck_joints.rs runs it in both engines. -->
<mujoco model="free_ball">
  <compiler angle="radian"/>
  <option timestep="0.001" gravity="0.3 -0.2 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="box" pos="0.5 -0.3 1.2" quat="0.9 0.1 0.3 -0.2">
      <freejoint name="box_free"/>
      <geom type="box" size="0.1 0.05 0.03" mass="0.7" pos="0.02 0 0.01"/>
      <site name="box_corner" pos="0.1 0.05 0.03"/>
    </body>
    <body name="link1" pos="0 0 1" euler="0.2 0 0.3">
      <joint name="shoulder" type="ball" pos="0 0 0.05" damping="0.05" stiffness="0.8" armature="0.01"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 -0.1" size="0.04" mass="1.3"/>
      <body name="link2" pos="0.3 0 -0.1">
        <joint name="elbow" axis="0 1 0.2" damping="0.02"/>
        <geom type="capsule" fromto="0 0 0 0 0.25 -0.05" size="0.03" mass="0.6"/>
        <body name="link3" pos="0 0.25 -0.05" quat="0.7 0 0.7 0">
          <joint name="wrist" type="ball" armature="0.002"/>
          <geom type="ellipsoid" size="0.05 0.03 0.02" mass="0.3" pos="0.05 0 0"/>
          <site name="tip" pos="0.1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
