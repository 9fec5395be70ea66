<mujoco model="bad">
  <worldbody>
    <site name="a" pos="0 0 1"/>
    <body name="b">
      <joint name="j"/>
      <geom name="g" size="0.1"/>
      <site name="s"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="t">
      <site site="a"/>
      <geom geom="g"/>
      <site site="s"/>
    </spatial>
  </tendon>
</mujoco>
