<!-- halfcar-mj scene: heightfield road, light and sky, shared by every vehicle; each
     <vehicle>_scene.xml includes its vehicle file and this one.
     build_model() replaces the heightfield's size and data with the road profile. -->
<mujoco model="halfcar scene">

  <statistic center="0 0 0.6" extent="4"/>

  <visual>
    <global offwidth="1920" offheight="1080" azimuth="-90" elevation="-10"/>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.35 0.35 0.35" specular="0 0 0"/>
    <quality shadowsize="4096"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.95 0.97 1" width="512" height="512"/>
    <texture name="asphalt" type="2d" builtin="checker" rgb1="0.32 0.32 0.34" rgb2="0.36 0.36 0.38" width="256" height="256" mark="edge" markrgb="0.9 0.9 0.9"/>
    <material name="asphalt" texture="asphalt" texrepeat="1 1" texuniform="true" reflectance="0"/>
    <material name="grass" rgba="0.35 0.55 0.3 1"/>
    <!-- A placeholder road 200 m long, flat; build_model() writes the real profile. -->
    <hfield name="road" nrow="3" ncol="101" size="100 1.5 0.01 0.2"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 -20 30" dir="0 0.5 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <geom name="ground" type="plane" size="0 0 0.05" pos="0 0 -0.25" material="grass" contype="0" conaffinity="0"/>
    <geom name="road" type="hfield" hfield="road" pos="100 0 0" material="asphalt" contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
