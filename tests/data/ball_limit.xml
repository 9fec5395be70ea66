<!-- A two-link pendulum on ball joints limited to 25° and 40° of rotation, started beyond and swinging into its
     cones under gravity, the knee with dry friction on its three DoFs; contacts off. tests/crosscheck_joints.rs
     compares it with MuJoCo. -->
<mujoco model="ball_limit">
  <option timestep="0.001">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="upper" pos="0 0 1">
      <joint name="hip" type="ball" range="0 25" damping="0.02"/>
      <geom type="capsule" fromto="0 0 0 0.3 0.05 -0.2" size="0.04" mass="1.1"/>
      <body name="lower" pos="0.3 0.05 -0.2">
        <joint name="knee" type="ball" range="0 40" armature="0.01" frictionloss="0.03"/>
        <geom type="box" size="0.15 0.03 0.02" pos="0.15 0 0" mass="0.5"/>
        <site name="foot" pos="0.3 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
