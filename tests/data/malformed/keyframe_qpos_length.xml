<mujoco model="keyframe with a qpos of the wrong length">
  <worldbody><body><joint name="a"/><geom size=".1"/><body><joint name="b"/><geom size=".1"/></body></body></worldbody>
  <keyframe>
    <key name="home" qpos="0.1 0.2 0.3"/>
  </keyframe>
</mujoco>
