<!-- Explicit pairs: without attributes (the pair defaults, whatever the geoms say), with every attribute, with
     some; through the main and a named <default><pair>; written with geom1's body after geom2's (swapped);
     several with one signature (file order kept); a pair of two geoms of one body; the world's floor. -->
<mujoco model="pairs">
  <default>
    <pair condim="4" friction="0.8 0.7"/>
    <geom solmix="2"/>
    <default class="soft">
      <pair solref="0.05 0.8" solimp="0.8 0.9 0.002" margin="0.002"/>
      <default class="softer">
        <pair solimp="0.7" gap="0.001" solreffriction="0.01"/>
      </default>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" friction="0.6" priority="2" condim="6"/>
    <body name="arm" pos="0 0 0.5">
      <joint name="hinge" axis="0 1 0"/>
      <geom name="upper" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" margin="0.01" gap="0.005"
            solref="0.004 1" solimp="0.95 0.99 0.001" priority="1" condim="1"/>
      <geom name="elbow" size="0.04" friction="1.2 0.01 0.001" solmix="0.5"/>
      <body name="fore" pos="0.3 0 0">
        <joint name="hinge2" axis="0 1 0"/>
        <geom name="lower" type="box" size="0.15 0.02 0.02" pos="0.15 0 0" condim="3" friction="0.9"/>
      </body>
    </body>
    <body name="ball" pos="0.5 0 0.2">
      <freejoint/>
      <geom name="ball" size="0.05" condim="6" friction="0.5 0.02 0.003" priority="-1"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="ball" geom2="floor"/>
    <pair name="lower_floor" geom1="lower" geom2="floor" condim="6" friction="0.1 0.2 0.3 0.4 0.5"
          solref="0.5 0.6" solreffriction="0.7 0.8" solimp="0.1 0.2 0.3 0.4 0.5" margin="0.3" gap="0.02"/>
    <pair class="soft" geom1="ball" geom2="upper"/>
    <pair class="softer" geom1="ball" geom2="elbow" friction="0.3"/>
    <pair geom1="upper" geom2="ball" condim="1"/>
    <pair geom1="floor" geom2="upper" margin="0.004"/>
    <pair name="within_arm" geom1="elbow" geom2="upper"/>
    <pair geom1="lower" geom2="ball" solref="-1000 -30"/>
    <pair geom1="floor" geom2="elbow" friction="0"/>
  </contact>
</mujoco>
