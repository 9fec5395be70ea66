<!-- The primitive scene with elliptic cones (impratio 10, condim 4 and 6, solreffriction) for tests/crosscheck_contacts.rs: a floor, free spheres, capsules and boxes close together,
     and a body with two geoms (MuJoCo's midphase sorts its contacts). Boxes collide only with the floor
     (contype/conaffinity 2) until the box colliders land. -->
<mujoco model="contact_primitives_elliptic">
  <option gravity="0 0 -9.81" cone="elliptic" impratio="10"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" conaffinity="3"/>
    <body name="ball_a" pos="0 0 0.3">
      <freejoint/>
      <geom name="ball_a" type="sphere" size="0.1" mass="1"/>
    </body>
    <body name="ball_b" pos="0.2 0 0.3">
      <freejoint/>
      <geom name="ball_b" type="sphere" size="0.07" mass="0.5" condim="4"/>
    </body>
    <body name="pill_a" pos="0 0.2 0.3">
      <freejoint/>
      <geom name="pill_a" type="capsule" size="0.05 0.1" mass="0.7" condim="6"/>
    </body>
    <body name="pill_b" pos="0 -0.2 0.3">
      <freejoint/>
      <geom name="pill_b" type="capsule" fromto="-0.1 0 0 0.1 0.02 0.01" size="0.04" mass="0.6"/>
    </body>
    <body name="crate" pos="0.3 0.3 0.3">
      <freejoint/>
      <geom name="crate" type="box" size="0.08 0.05 0.03" contype="2" conaffinity="2" mass="1.2"/>
    </body>
    <body name="dumbbell" pos="-0.3 0 0.3">
      <freejoint/>
      <geom name="bar" type="capsule" size="0.03 0.12" euler="0 90 0" mass="0.4"/>
      <geom name="bell" type="sphere" size="0.06" pos="0.12 0 0" mass="0.4"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="pill_b" geom2="floor" condim="6" friction="0.8 0.8 0.01 0.001 0.001" solreffriction="0.03 1"/>
    <pair geom1="ball_a" geom2="pill_a" condim="1" margin="0.01" gap="0.004"/>
  </contact>
</mujoco>
