<!-- Short o_solref, o_solimp, o_friction keep the defaults' remaining numbers; a second <option> writes over the
     first; the pyramidal cone named; flags at their defaults written out. -->
<mujoco model="options_partial">
  <option cone="pyramidal" o_solref="0.05" o_solimp="0.7 0.8" o_friction="0.3 0.2 0.1 0.05 0.01"/>
  <option o_friction="2" impratio="0.5" ccd_iterations="0" ccd_tolerance="0">
    <flag override="disable" filterparent="enable" multiccd="enable"/>
  </option>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.2">
      <freejoint/>
      <geom size="0.05"/>
    </body>
  </worldbody>
</mujoco>
