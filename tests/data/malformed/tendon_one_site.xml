<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
      <site name="s"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="t">
      <site site="s"/>
    </spatial>
  </tendon>
</mujoco>
