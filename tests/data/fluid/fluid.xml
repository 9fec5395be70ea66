<!-- MuJoCo's inertia-box fluid model with density, viscosity and wind: a hinge-slide-ball chain and a standalone
     free body; tests/crosscheck_fluid.rs compares qfrc_passive and 5 s runs with MuJoCo 4.0.1 -->
<mujoco model="fluid">
  <option timestep="0.002" integrator="implicitfast" density="1000" viscosity="0.02" wind="0.6 -0.4 0.3">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="arm" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.05"/>
      <geom type="box" size="0.2 0.03 0.02" pos="0.2 0 0" density="1200"/>
      <body name="slider" pos="0.4 0 0" quat="0.9 0.2 0.3 0.1">
        <joint name="slide" type="slide" axis="1 0 0" range="-0.1 0.1"/>
        <geom type="capsule" size="0.02 0.1" euler="0 90 0" density="900"/>
        <body name="ball" pos="0.1 0 0">
          <joint name="ball" type="ball"/>
          <geom type="ellipsoid" size="0.06 0.03 0.015" pos="0.05 0.01 0" euler="10 20 30" density="1500"/>
        </body>
      </body>
    </body>
    <body name="free" pos="0.5 0.5 1">
      <freejoint/>
      <geom type="box" size="0.05 0.03 0.01" pos="0.01 0.005 0" euler="5 -10 15" density="1800"/>
    </body>
  </worldbody>
</mujoco>
