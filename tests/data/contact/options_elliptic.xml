<!-- Contact options: elliptic cone, impratio, every o_* parameter, override on, filterparent and multiccd off,
     convex-collision settings. -->
<mujoco model="options_elliptic">
  <option cone="elliptic" impratio="10" o_margin="0.002" o_solref="0.01 0.9" o_solimp="0.8 0.95 0.002 0.4 3"
          o_friction="0.5 0.4 0.01 0.0002 0.0003" ccd_iterations="80" ccd_tolerance="1e-8">
    <flag override="enable" filterparent="disable" multiccd="disable"/>
  </option>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.2">
      <freejoint/>
      <geom type="box" size="0.05 0.05 0.05" condim="4"/>
    </body>
  </worldbody>
</mujoco>
