<!-- A small arm for the actuator cross-check (tests/crosscheck_actuators.rs): every actuator type and default
     path this engine models, ctrl/force/joint force ranges, gravcomp on moving and welded bodies, and a joint
     whose gravity compensation is an actuator force. -->
<mujoco model="actuators_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0.2 -0.1 -9.81" integrator="implicitfast">
    <flag contact="disable"/>
  </option>
  <default>
    <joint damping="0.05" armature="0.01"/>
    <general gaintype="fixed" biastype="affine" gainprm="30" biasprm="0 -30 -3"/>
    <default class="servo">
      <position kp="40" kv="4" forcerange="-8 8"/>
      <default class="soft">
        <position kp="15" dampratio="0.8"/>
      </default>
    </default>
    <default class="wrist">
      <velocity kv="2" ctrlrange="-3 3"/>
    </default>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0.5" gravcomp="1">
      <joint name="j0" axis="0 0 1" range="-2.5 2.5"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.05"/>
      <body name="upper" pos="0 0 0.2" gravcomp="0.5">
        <joint name="j1" axis="0 1 0" range="-1.8 1.8" actuatorgravcomp="true" actuatorfrcrange="-20 20"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.04"/>
        <body name="fore" pos="0.4 0 0">
          <joint name="j2" axis="0 1 0" range="-2 2" damping="0.3"/>
          <inertial pos="0.15 0.01 0" mass="0.8" diaginertia="0.004 0.005 0.003"/>
          <body name="hand" pos="0.3 0 0" gravcomp="1.5">
            <joint name="j3" axis="1 0 0"/>
            <joint name="s4" type="slide" axis="1 0 0" range="-0.05 0.1"/>
            <geom type="box" size="0.04 0.03 0.02" mass="0.3"/>
            <body name="tool" pos="0.05 0 0" gravcomp="1">
              <geom type="sphere" size="0.03" mass="0.2"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="p0" joint="j0" class="servo" ctrlrange="-2 2"/>
    <general name="g1" joint="j1" gear="2"/>
    <position name="p2" joint="j2" class="soft" inheritrange="0.9"/>
    <velocity name="v3" joint="j3" class="wrist" gear="1.5"/>
    <general name="a4" joint="s4" gaintype="affine" gainprm="5 -20 -2" biastype="affine" biasprm="0.5 -100 -10"
             ctrlrange="-1 1" forcerange="-15 15"/>
    <motor name="m3" joint="j3" gear="0.5" ctrlrange="-1 1"/>
    <motor name="m0" joint="j0" ctrllimited="false" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
