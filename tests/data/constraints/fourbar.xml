<!-- A planar four-bar linkage: two cranks from the ground closed by a coupler whose end is connected to the
     second crank (connect, body semantics), plus a site-semantics connect closing a second loop. -->
<mujoco model="fourbar">
  <option timestep="0.002"><flag contact="disable"/></option>
  <worldbody>
    <body name="crank1" pos="0 0 1">
      <joint name="c1" axis="0 1 0" damping="0.05"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.02" mass="0.5"/>
      <body name="coupler" pos="0 0 0.3">
        <joint name="k" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.02" mass="0.7"/>
        <site name="coupler_end" pos="0.5 0 0"/>
      </body>
    </body>
    <body name="crank2" pos="0.5 0 1">
      <joint name="c2" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.02" mass="0.5"/>
      <site name="crank2_end" pos="0 0 0.3"/>
    </body>
    <body name="arm" pos="1.2 0 1" euler="0 30 0">
      <joint name="a1" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.02" mass="0.5"/>
      <body name="fore" pos="0.4 0 0">
        <joint name="a2" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.02" mass="0.4"/>
        <site name="tip" pos="0.4 0 0"/>
      </body>
    </body>
    <site name="anchor" pos="1.6 0 0.6"/>
  </worldbody>
  <equality>
    <connect name="close" body1="coupler" body2="crank2" anchor="0.5 0 0" solref="0.005 1"/>
    <connect name="pin" site1="tip" site2="anchor"/>
  </equality>
</mujoco>
