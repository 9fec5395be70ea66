<!-- Friction loss: dry friction on hinge and slide joints (defaults and per joint, solreffriction /
     solimpfriction), on a fixed tendon, mixed with a joint limit and a joint equality; MuJoCo's order of rows:
     equality, DoF friction, tendon friction, limits. -->
<mujoco model="friction">
  <option timestep="0.002"><flag contact="disable"/></option>
  <default>
    <joint frictionloss="0.4" damping="0.05"/>
  </default>
  <worldbody>
    <body name="a1" pos="0 0 1">
      <joint name="a1x" axis="1 0 0" range="-0.6 0.6"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.6"/>
      <body name="a2" pos="0.3 0 0">
        <joint name="a2y" axis="0 1 0" frictionloss="1.2" solreffriction="0.01 0.8"
               solimpfriction="0.8 0.9 0.01 0.4 3"/>
        <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.02" mass="0.4"/>
        <body name="a3" pos="0.25 0 0">
          <joint name="a3s" type="slide" axis="1 0 0" frictionloss="2" range="-0.1 0.1"/>
          <geom type="box" size="0.04 0.03 0.02" mass="0.3"/>
        </body>
      </body>
    </body>
    <body name="b1" pos="0 0.5 1">
      <joint name="b1z" axis="0 0 1" frictionloss="0"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"/>
      <body name="b2" pos="0.3 0 0">
        <joint name="b2x" axis="1 0 0" frictionloss="0"/>
        <geom type="box" size="0.05 0.03 0.02" mass="0.4" pos="0.05 0 0"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="pair" frictionloss="0.7" solreffriction="0.03 1.2">
      <joint joint="b1z" coef="1"/>
      <joint joint="b2x" coef="-0.5"/>
    </fixed>
  </tendon>
  <equality>
    <joint joint1="a1x" joint2="b1z" polycoef="0 0.5 0 0 0"/>
  </equality>
</mujoco>
