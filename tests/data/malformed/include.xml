<mujoco model="bad">
  <include file="other.xml"/>
</mujoco>
