<!-- A two-link arm whose capsule links end in a ball pressing the floor under position servos
     (tests/crosscheck_contacts.rs): 2 s runs agree with MuJoCo. -->
<mujoco model="contact_pressing">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="upper" pos="0 0 0.5">
      <joint name="shoulder" type="hinge" axis="0 1 0" damping="0.5"/>
      <geom name="upper" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
      <body name="lower" pos="0.3 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0" damping="0.5"/>
        <geom name="lower" type="capsule" fromto="0 0 0 0 0 -0.35" size="0.025" mass="0.6"/>
        <geom name="tip" type="sphere" pos="0 0 -0.38" size="0.04" mass="0.2" condim="6"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="shoulder" joint="shoulder" kp="60" kv="2"/>
    <position name="elbow" joint="elbow" kp="40" kv="1"/>
  </actuator>
</mujoco>
