<!-- Geom contact parameters through default classes: nested classes writing vectors component by component over
     their parents', a childclass, a second top-level <default>, a class overridden by the element's own numbers. -->
<mujoco model="geom_classes">
  <default>
    <geom friction="0.7 0.01 0.002" solimp="0.8 0.9 0.002 0.4 3" solref="0.03 1.1" margin="0.001"/>
    <default class="grip">
      <geom friction="1.5" condim="4" priority="1" solimp="0.95 0.99" solmix="10"/>
      <default class="pad">
        <geom friction="2 0.05" solref="0.01" gap="0.0005" condim="6" priority="2"/>
      </default>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2"/>
    </default>
  </default>
  <default>
    <geom solimp="0.85"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" friction="1"/>
    <body name="hand" childclass="grip" pos="0 0 0.3">
      <freejoint/>
      <geom name="palm" type="box" size="0.05 0.05 0.02"/>
      <geom name="pad_l" class="pad" type="box" size="0.01 0.02 0.02" pos="0.05 0 -0.03"/>
      <geom name="pad_r" class="pad" type="box" size="0.01 0.02 0.02" pos="-0.05 0 -0.03" friction="0.9"
            solimp="0.5 0.6 0.01"/>
      <geom name="shell" class="visual" type="sphere" size="0.08"/>
      <geom name="tip" type="sphere" size="0.01" pos="0 0 -0.06" solref="-2000 -40" margin="0" solmix="0"/>
    </body>
    <body name="cup" pos="0.3 0 0.1">
      <freejoint/>
      <geom type="cylinder" size="0.04 0.05" condim="1" priority="-4" solimp="0.1 0.2 0.3 0.4 0.5"/>
    </body>
  </worldbody>
</mujoco>
