<!-- The roll_car on the road scene (road, light, sky: scene.xml). -->
<mujoco model="roll_car scene">
  <include file="roll_car.xml"/>
  <include file="scene.xml"/>
</mujoco>
