<mujoco model="bad">
  <default>
    <default>
      <geom size="1"/>
    </default>
  </default>
</mujoco>
