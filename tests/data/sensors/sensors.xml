<!-- Sensor scene for tests/crosscheck_sensors.rs: a floor, a free box and a free ball resting on or pressed
     into it, and a motor-driven two-link arm whose welded hand touches the floor and the ball. Sites carry
     touch, force and torque sensors; frame sensors read bodies, xbodies, geoms and sites with and without a
     reference frame; joint and actuator sensors read the arm. Some sensors have a noise (metadata only) or a
     cutoff (which clamps); a geom distance, a rangefinder and a user sensor (not computed by this engine) sit
     between the others so that the addresses after them must be MuJoCo's. Only plane, sphere, capsule and box-plane pairs collide: the box
     collides with the floor alone (contype/conaffinity 2). -->
<mujoco model="sensor_scene">
  <option gravity="0 0 -9.81" magnetic="0.1 -0.4 0.2"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" conaffinity="3"/>
    <body name="crate" pos="0.3 0.3 0.1">
      <freejoint/>
      <geom name="crate" type="box" size="0.08 0.05 0.03" contype="2" conaffinity="2" mass="1.2"/>
      <site name="crate_bottom" type="box" size="0.085 0.055 0.01" pos="0 0 -0.03"/>
      <site name="crate_top" pos="0.02 -0.01 0.03" euler="10 20 30"/>
    </body>
    <body name="ball" pos="0 0 0.1">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.1" mass="1"/>
      <site name="ball_zone" type="sphere" size="0.1"/>
      <site name="ball_side" type="ellipsoid" size="0.05 0.04 0.08" pos="0.06 0 -0.04"/>
    </body>
    <body name="arm" pos="-0.3 0 0.35">
      <joint name="shoulder" type="hinge" axis="0 1 0" range="-1.6 1.6" damping="0.1"/>
      <geom name="upper" type="capsule" fromto="0 0 0 0.25 0 0" size="0.03" mass="0.8"/>
      <site name="shoulder_site" pos="0.01 0 0" euler="0 0 40"/>
      <body name="forearm" pos="0.25 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0" range="-2 2"/>
        <geom name="lower" type="capsule" fromto="0 0 0 0.22 0 0" size="0.025" mass="0.5"/>
        <site name="elbow_site" pos="0.02 0 0.01" euler="30 0 -20"/>
        <body name="hand" pos="0.24 0 0" euler="0 30 0">
          <geom name="hand" type="sphere" size="0.04" mass="0.3"/>
          <site name="palm" type="capsule" size="0.03 0.02" pos="0.01 0 0"/>
          <site name="wrist" pos="-0.02 0 0" euler="0 -30 10"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="2" ctrlrange="-1 1"/>
    <motor name="elbow_motor" joint="elbow" gear="1"/>
  </actuator>
  <sensor>
    <touch name="crate_touch" site="crate_bottom"/>
    <touch name="ball_touch" site="ball_zone" cutoff="6"/>
    <touch name="ball_side_touch" site="ball_side" noise="0.5"/>
    <touch name="palm_touch" site="palm"/>
    <force name="elbow_force" site="elbow_site"/>
    <torque name="elbow_torque" site="elbow_site" noise="0.1"/>
    <force name="shoulder_force" site="shoulder_site" cutoff="8"/>
    <torque name="shoulder_torque" site="shoulder_site"/>
    <force name="wrist_force" site="wrist"/>
    <torque name="wrist_torque" site="wrist" cutoff="0.3"/>
    <force name="crate_force" site="crate_top"/>
    <distance name="ball_crate" geom1="ball" geom2="crate"/>
    <magnetometer name="tip_mag" site="palm"/>
    <torque name="crate_torque" site="crate_top"/>
    <rangefinder name="palm_range" site="palm"/>
    <user name="custom" dim="2" needstage="acc" datatype="real"/>
    <framepos name="forearm_com" objtype="body" objname="forearm"/>
    <framepos name="arm_origin" objtype="xbody" objname="arm"/>
    <framepos name="ball_geom" objtype="geom" objname="ball" cutoff="0.2"/>
    <framepos name="palm_in_arm" objtype="site" objname="palm" reftype="xbody" refname="arm"/>
    <framepos name="crate_in_ball" objtype="geom" objname="crate" reftype="body" refname="ball"/>
    <framequat name="hand_quat" objtype="xbody" objname="hand"/>
    <framequat name="forearm_iquat" objtype="body" objname="forearm"/>
    <framequat name="crate_geom_quat" objtype="geom" objname="crate"/>
    <framequat name="wrist_in_crate" objtype="site" objname="wrist" reftype="site" refname="crate_top"/>
    <framequat name="upper_in_hand" objtype="geom" objname="upper" reftype="body" refname="hand"/>
    <framelinvel name="palm_vel" objtype="site" objname="palm"/>
    <framelinvel name="ball_vel" objtype="body" objname="ball" cutoff="0.7"/>
    <framelinvel name="crate_geom_vel" objtype="geom" objname="crate"/>
    <framelinvel name="palm_vel_in_ball" objtype="site" objname="palm" reftype="xbody" refname="ball"/>
    <framelinvel name="hand_vel_in_crate" objtype="xbody" objname="hand" reftype="geom" refname="crate"/>
    <jointpos name="shoulder_pos" joint="shoulder"/>
    <jointpos name="elbow_pos" joint="elbow" cutoff="1"/>
    <jointvel name="shoulder_vel" joint="shoulder" noise="0.01"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <actuatorfrc name="shoulder_frc" actuator="shoulder_motor"/>
    <actuatorfrc name="elbow_frc" actuator="elbow_motor" cutoff="0.5"/>
    <accelerometer name="palm_acc" site="palm"/>
    <accelerometer name="crate_acc" site="crate_top" cutoff="20"/>
    <gyro name="crate_gyro" site="crate_top"/>
    <velocimeter name="wrist_vel" site="wrist" cutoff="0.8"/>
    <framexaxis name="palm_x_in_ball" objtype="site" objname="palm" reftype="xbody" refname="ball"/>
    <frameyaxis name="crate_y" objtype="geom" objname="crate"/>
    <framezaxis name="forearm_z" objtype="body" objname="forearm"/>
    <frameangvel name="hand_w" objtype="xbody" objname="hand"/>
    <frameangvel name="wrist_w_in_crate" objtype="site" objname="wrist" reftype="geom" refname="crate"/>
    <framelinacc name="palm_lin_acc" objtype="site" objname="palm"/>
    <frameangacc name="forearm_ang_acc" objtype="body" objname="forearm"/>
    <framelinacc name="ball_lin_acc" objtype="geom" objname="ball" cutoff="15"/>
    <subtreecom name="arm_com" body="arm"/>
    <subtreecom name="world_com" body="world"/>
    <subtreelinvel name="arm_linvel" body="arm"/>
    <subtreelinvel name="world_linvel" body="world" cutoff="0.4"/>
    <subtreeangmom name="forearm_angmom" body="forearm"/>
    <subtreeangmom name="world_angmom" body="world"/>
    <jointactuatorfrc name="shoulder_act" joint="shoulder"/>
    <actuatorpos name="shoulder_len" actuator="shoulder_motor"/>
    <actuatorvel name="elbow_rate" actuator="elbow_motor"/>
    <clock name="time"/>
  </sensor>
</mujoco>
