<!-- Joint equalities: a quartic coupling (polycoef), a joint held at an offset (no joint2), and a tendon equality
     between two fixed tendons; equality defaults and an inactive equality. -->
<mujoco model="joint_equality">
  <option timestep="0.002"><flag contact="disable"/></option>
  <default>
    <equality solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </default>
  <worldbody>
    <body name="a" pos="0 0 1">
      <joint name="ja" axis="0 1 0" ref="10" range="-80 80"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
      <body name="b" pos="0.3 0 0">
        <joint name="jb" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="0.8"/>
      </body>
    </body>
    <body name="c" pos="0 1 1">
      <joint name="jc" axis="1 0 0"/>
      <geom type="capsule" fromto="0 0 0 0 0.3 0" size="0.03" mass="0.5"/>
      <body name="d" pos="0 0.3 0">
        <joint name="jd" type="slide" axis="0 1 0"/>
        <geom type="sphere" size="0.04" mass="0.4"/>
      </body>
    </body>
    <body name="e" pos="1 0 1">
      <joint name="je" axis="0 1 0"/>
      <geom type="sphere" size="0.04" mass="0.4" pos="0.1 0 0"/>
    </body>
  </worldbody>
  <tendon>
    <fixed name="t1"><joint joint="jc" coef="1"/><joint joint="jd" coef="2"/></fixed>
    <fixed name="t2"><joint joint="ja" coef="0.3"/></fixed>
  </tendon>
  <equality>
    <joint name="quartic" joint1="jb" joint2="ja" polycoef="0.1 -0.7 0.3 0.2 -0.1"/>
    <joint name="hold" joint1="je" polycoef="0.2 0 0 0 0" solref="0.02 0.7"/>
    <tendon name="tt" tendon1="t1" tendon2="t2" polycoef="0 1.5 0.2 0 0" solimp="0.9 0.95 0.002 0.5 2"/>
    <joint name="off" joint1="jc" joint2="je" active="false"/>
  </equality>
</mujoco>
