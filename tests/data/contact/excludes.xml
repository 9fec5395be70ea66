<!-- Excludes written in any body order, with the world, with a name, repeated, in two <contact> sections. -->
<mujoco model="excludes">
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="base">
      <geom size="0.1"/>
      <body name="link1" pos="0 0 0.2">
        <joint axis="0 0 1"/>
        <geom type="capsule" size="0.03 0.1"/>
        <body name="link2" pos="0 0 0.2">
          <joint axis="0 1 0"/>
          <geom type="capsule" size="0.03 0.1"/>
          <body name="link3" pos="0 0 0.2">
            <joint axis="0 1 0"/>
            <geom type="box" size="0.03 0.03 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude name="l3_base" body1="link3" body2="base"/>
    <exclude body1="link1" body2="link3"/>
    <exclude body1="world" body2="link2"/>
  </contact>
  <contact>
    <exclude name="again" body1="link3" body2="link1"/>
    <exclude body1="link2" body2="link1"/>
    <pair geom1="floor" geom2="floor"/>
  </contact>
</mujoco>
