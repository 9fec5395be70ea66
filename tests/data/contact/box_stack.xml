<!-- Ten boxes stacked on a floor, each a little rotated (benches/step.rs and tests/crosscheck_contacts.rs): box-box
     and box-plane contacts, a chaotic scene whose agreement with MuJoCo holds for a stated horizon. -->
<mujoco model="box_stack">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="box0" pos="0.003 0.000 0.0500" euler="0 0 0">
      <freejoint/>
      <geom name="box0" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box1" pos="-0.003 0.002 0.1510" euler="0 0 7">
      <freejoint/>
      <geom name="box1" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box2" pos="0.003 0.004 0.2520" euler="0 0 14">
      <freejoint/>
      <geom name="box2" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box3" pos="-0.003 0.006 0.3530" euler="0 0 21">
      <freejoint/>
      <geom name="box3" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box4" pos="0.003 0.008 0.4540" euler="0 0 28">
      <freejoint/>
      <geom name="box4" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box5" pos="-0.003 0.010 0.5550" euler="0 0 35">
      <freejoint/>
      <geom name="box5" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box6" pos="0.003 0.012 0.6560" euler="0 0 42">
      <freejoint/>
      <geom name="box6" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box7" pos="-0.003 0.014 0.7570" euler="0 0 49">
      <freejoint/>
      <geom name="box7" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box8" pos="0.003 0.016 0.8580" euler="0 0 56">
      <freejoint/>
      <geom name="box8" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
    <body name="box9" pos="-0.003 0.018 0.9590" euler="0 0 63">
      <freejoint/>
      <geom name="box9" type="box" size="0.08 0.06 0.05" mass="0.5"/>
    </body>
  </worldbody>
</mujoco>
