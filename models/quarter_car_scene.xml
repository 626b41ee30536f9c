<!-- The quarter_car on the road scene (road, light, sky: scene.xml). -->
<mujoco model="quarter_car scene">
  <include file="quarter_car.xml"/>
  <include file="scene.xml"/>
</mujoco>
