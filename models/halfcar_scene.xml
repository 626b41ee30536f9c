<!-- The halfcar on the road scene (road, light, sky: scene.xml). -->
<mujoco model="halfcar scene">
  <include file="halfcar.xml"/>
  <include file="scene.xml"/>
</mujoco>
