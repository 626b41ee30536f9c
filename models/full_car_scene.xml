<!-- The full_car on the road scene (road, light, sky: scene.xml). -->
<mujoco model="full_car scene">
  <include file="full_car.xml"/>
  <include file="scene.xml"/>
</mujoco>
