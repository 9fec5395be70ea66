<mujoco model="bad">
  <default>
    <default class="c">
      <geom condim="5"/>
    </default>
  </default>
  <worldbody>
    <geom class="c" size="0.1"/>
  </worldbody>
</mujoco>
