<!-- Resting contacts for tests/crosscheck_contacts.rs: a ball, a lying capsule and a box settle on the floor
     from just above it, and a pill leans on the ball; 2 s runs agree with MuJoCo. -->
<mujoco model="contact_resting">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="ball" pos="0 0 0.102">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.1" mass="1"/>
    </body>
    <body name="pill" pos="0.5 0 0.06" euler="0 90 0">
      <freejoint/>
      <geom name="pill" type="capsule" size="0.05 0.15" mass="0.8"/>
    </body>
    <body name="crate" pos="-0.5 0 0.052" euler="0 0 30">
      <freejoint/>
      <geom name="crate" type="box" size="0.1 0.07 0.05" mass="2"/>
    </body>
    <body name="leaner" pos="0.16 0 0.25" euler="0 -40 0">
      <freejoint/>
      <geom name="leaner" type="capsule" size="0.03 0.12" mass="0.3" condim="4"/>
    </body>
  </worldbody>
</mujoco>
