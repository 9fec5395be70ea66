<!-- Welds: a two-link chain's tip welded to the world at its qpos0 pose (relpose from qpos0), two chains welded
     to each other with an explicit relpose and torquescale, and a site weld. -->
<mujoco model="weld">
  <option timestep="0.002"><flag contact="disable"/></option>
  <worldbody>
    <body name="p1" pos="0 0 1">
      <joint name="p1x" axis="1 0 0"/>
      <joint name="p1y" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"/>
      <body name="p2" pos="0.3 0 0" euler="0 0 20">
        <joint name="p2z" axis="0 0 1"/>
        <joint name="p2s" type="slide" axis="1 0 0"/>
        <geom type="box" size="0.05 0.03 0.02" mass="0.4" pos="0.05 0 0"/>
      </body>
    </body>
    <body name="q1" pos="0 0.5 1">
      <joint name="q1x" axis="1 0 0"/>
      <joint name="q1z" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"/>
      <body name="q2" pos="0.3 0 0">
        <joint name="q2y" axis="0 1 0"/>
        <geom type="box" size="0.05 0.03 0.02" mass="0.4" pos="0.05 0 0"/>
        <site name="q2s" pos="0.1 0 0" euler="10 0 0"/>
      </body>
    </body>
    <body name="r1" pos="0 -0.5 1">
      <joint name="r1y" axis="0 1 0"/>
      <joint name="r1z" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.5"/>
      <site name="r1s" pos="0.3 0 0" euler="0 15 0"/>
    </body>
  </worldbody>
  <equality>
    <weld name="to_world" body1="p2" anchor="0.1 0 0" solref="0.01 1"/>
    <weld name="chains" body1="q2" body2="p1" relpose="0 0.5 0 0.9 0.1 0.2 0" torquescale="0.5" anchor="0.05 0 0"/>
    <weld name="sites" site1="r1s" site2="q2s" torquescale="2"/>
  </equality>
</mujoco>
