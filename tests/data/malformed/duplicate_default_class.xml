<mujoco model="bad">
  <default>
    <default class="a"/>
    <default class="a"/>
  </default>
</mujoco>
