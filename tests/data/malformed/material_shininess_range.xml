<mujoco model="bad">
  <asset>
    <material name="shiny" shininess="2"/>
  </asset>
  <worldbody>
    <body name="b">
      <geom size="0.1" material="shiny"/>
    </body>
  </worldbody>
</mujoco>
