<mujoco model="bad">
  <worldbody>
    <body name="b">
      <joint/>
    </body>
  </worldbody>
</mujoco>
