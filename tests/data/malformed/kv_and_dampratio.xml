<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint name="j"/>
      <geom size="0.1"/>
    </body>
  </worldbody>
  <actuator>
    <position joint="j" kp="10" kv="1" dampratio="1"/>
  </actuator>
</mujoco>
