<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="j" ctrlrange="1 -1" ctrllimited="true"/>
  </actuator>
</mujoco>
