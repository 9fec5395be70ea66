<mujoco model="bad">
  <asset>
    <mesh file="a.stl"/>
    <mesh name="a" file="b.stl"/>
  </asset>
</mujoco>
