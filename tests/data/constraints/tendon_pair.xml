<!-- Two hinges coupled by a limited fixed tendon with a spring deadband and damping; joint limits with their own
     solreflimit/solimplimit; a tendon default class. -->
<mujoco model="tendon_pair">
  <option timestep="0.002"><flag contact="disable"/></option>
  <default>
    <tendon damping="0.3"/>
    <default class="stiff">
      <tendon stiffness="4" solreflimit="0.01 0.8" solimplimit="0.8 0.9 0.01"/>
    </default>
  </default>
  <worldbody>
    <body name="l1" pos="0 0 1">
      <joint name="h1" axis="0 1 0" range="-90 90" solreflimit="0.03 1.2" solimplimit="0.85 0.97 0.002 0.4 3"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1"/>
      <body name="l2" pos="0.4 0 0">
        <joint name="h2" axis="0 1 0" range="-60 60" damping="0.1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="0.6"/>
        <body name="l3" pos="0.3 0 0">
          <joint name="s3" type="slide" axis="1 0 0" range="-0.1 0.1"/>
          <geom type="sphere" size="0.05" mass="0.3"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="couple" class="stiff" range="-0.4 0.5" springlength="-0.1 0.2">
      <joint joint="h1" coef="0.5"/>
      <joint joint="h2" coef="-0.8"/>
    </fixed>
    <fixed name="slider" limited="true" range="-0.05 0.06" stiffness="20">
      <joint joint="s3" coef="1"/>
      <joint joint="h2" coef="0.05"/>
    </fixed>
  </tendon>
</mujoco>
