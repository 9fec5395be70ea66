<mujoco model="bad">
  <worldbody>
    <body name="base">
      <joint name="j"/>
      <geom size="0.1"/>
      <body name="floating" pos="0 0 1">
        <freejoint/>
        <geom size="0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
