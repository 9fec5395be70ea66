<!-- Equality constraints and a spatial tendon for tests/crosscheck_sensors.rs: connect and weld constraints, by
     bodies and by sites, between a two-link arm, a free box, a slider and the world, and a limited spatial
     tendon with a spring-damper, friction loss and a motor, and a limited ball joint, with force and torque
     sensors on the bodies they pull and the joint, tendon and actuator sensors: their forces enter cfrc_ext (MuJoCo's mj_rnePostConstraint) and the sensors' interaction wrenches.
     Contacts are off. -->
<mujoco model="sensor_equality">
  <option gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="a" pos="0 0 1">
      <joint name="a1" type="hinge" axis="0 1 0" range="-2 2"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/>
      <site name="a_site" pos="0.1 0 0" euler="0 0 30"/>
      <body name="b" pos="0.3 0 0">
        <joint name="b1" type="hinge" axis="0 1 0" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"/>
        <site name="b_tip" pos="0.3 0 0"/>
        <site name="b_mid" pos="0.15 0 0.01" euler="10 0 0"/>
      </body>
    </body>
    <body name="c" pos="0.5 0.2 0.8">
      <freejoint/>
      <geom type="box" size="0.05 0.04 0.03" mass="0.7"/>
      <site name="c_site" pos="0.02 0 0" euler="0 20 0"/>
    </body>
    <body name="e" pos="0.2 -0.4 0.6">
      <joint name="e_ball" type="ball" range="0 60"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.2" size="0.02" mass="0.4"/>
      <site name="e_site" pos="0 0 -0.2"/>
    </body>
    <body name="d" pos="-0.3 0 0.5">
      <joint name="d1" type="slide" axis="0 0 1" range="-1 1"/>
      <geom type="sphere" size="0.05" mass="0.3"/>
      <site name="d_site" pos="0 0.01 0"/>
    </body>
  </worldbody>
  <equality>
    <connect body1="b" body2="world" anchor="0.3 0 0"/>
    <weld site1="c_site" site2="b_mid"/>
    <connect site1="d_site" site2="a_site"/>
    <weld body1="d" body2="c" torquescale="0.5"/>
  </equality>
  <tendon>
    <spatial name="rope" stiffness="40" damping="2" springlength="0.3" range="0.2 0.7" frictionloss="0.5">
      <site site="a_site"/>
      <site site="c_site"/>
      <site site="b_tip"/>
    </spatial>
  </tendon>
  <actuator>
    <motor name="winch" tendon="rope" gear="3"/>
  </actuator>
  <sensor>
    <ballquat name="e_quat" joint="e_ball"/>
    <ballangvel name="e_w" joint="e_ball"/>
    <tendonpos name="rope_len" tendon="rope"/>
    <tendonvel name="rope_rate" tendon="rope" cutoff="0.5"/>
    <tendonlimitpos name="rope_limit_pos" tendon="rope"/>
    <tendonlimitvel name="rope_limit_vel" tendon="rope"/>
    <tendonlimitfrc name="rope_limit_frc" tendon="rope"/>
    <jointlimitpos name="d_limit_pos" joint="d1"/>
    <jointlimitvel name="d_limit_vel" joint="d1"/>
    <jointlimitfrc name="d_limit_frc" joint="d1"/>
    <jointlimitfrc name="a_limit_frc" joint="a1" cutoff="3"/>
    <actuatorpos name="winch_len" actuator="winch"/>
    <actuatorvel name="winch_rate" actuator="winch"/>
    <accelerometer name="e_acc" site="e_site"/>
    <force name="e_force" site="e_site"/>
    <force name="a_force" site="a_site"/>
    <torque name="a_torque" site="a_site"/>
    <force name="b_force" site="b_mid"/>
    <torque name="b_torque" site="b_mid"/>
    <force name="c_force" site="c_site"/>
    <torque name="c_torque" site="c_site"/>
    <force name="d_force" site="d_site"/>
    <torque name="d_torque" site="d_site"/>
  </sensor>
</mujoco>
