<!--
  halfcar-mj: pitch-plane half-car with active suspension.

  Requires MuJoCo >= 3.3. Licence: MIT (as the package).

  States and conventions follow the seed paper (Sheykhi Kish Khale & Tourajzadeh,
  "Active control of the bounce and roll of a suspension system using optimal and
  fuzzy approaches", 2025): bounce z_c and pitch phi of the body (positive pitch
  lowers the front), vertical travel of the front and rear unsprung masses,
  actuators u_f and u_r acting across the suspensions.

  The numbers below are the seed's Table 2 so that this file loads on its own;
  halfcar_mj.model.build_model() overwrites every physical value from a
  VehicleParams (the one source of truth) by name through mujoco.MjSpec.

  The car is carried along +x by the mocap body "carrier". Each tire is a linear
  spring (and optional damper) tendon from the wheel centre to a mocap "road point"
  that the simulation loop places on the heightfield under the wheel; a contact
  would not be a linear tire spring (soft constraints blend accelerations).
  ModelOptions(tire="contact") adds, in code (halfcar_mj.tire), a tread per corner under
  its road point: a wheel-sized cylinder in hard contact with the heightfield, on which
  this tendon then ends.
-->
<mujoco model="halfcar">
  <compiler angle="radian" autolimits="true"/>

  <!-- Euler (semi-implicit): its step is reproduced exactly by the analytic discretisation; see README. -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <asset>
    <material name="body_paint" rgba="0.75 0.2 0.15 0.6"/>
    <material name="glass" rgba="0.6 0.7 0.8 0.9"/>
    <material name="tire_rubber" rgba="0.12 0.12 0.12 0.75"/>
    <material name="hub_metal" rgba="0.7 0.7 0.72 0.6"/>
    <material name="road_point" rgba="0.2 0.5 0.95 1"/>
  </asset>

  <default>
    <default class="vehicle">
      <geom contype="0" conaffinity="0" group="1" density="0"/>
      <site group="3" size="0.03"/>
      <default class="wheel">
        <geom type="cylinder" size="0.3 0.12" zaxis="0 1 0" material="tire_rubber"/>
      </default>
      <default class="hub">
        <geom type="cylinder" size="0.15 0.125" zaxis="0 1 0" material="hub_metal"/>
      </default>
      <default class="suspension">
        <tendon width="0.04" rgba="0.9 0.75 0.1 1"/>
      </default>
      <default class="tire">
        <tendon width="0.025" rgba="0.2 0.5 0.95 1"/>
      </default>
      <default class="road_point">
        <geom type="sphere" size="0.04" material="road_point"/>
      </default>
      <default class="actuator">
        <general ctrlrange="-3000 3000"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="carrier" mocap="true" childclass="vehicle">
      <camera name="side" pos="-0.25 -6.5 0.95" xyaxes="1 0 0 0 0.03 1" fovy="40"/>
      <camera name="chase" pos="-7.5 -4.5 2.8" xyaxes="0.5145 -0.8575 0 0.2 0.12 0.97" fovy="40"/>
      <!-- Sprung mass. Its frame is at the CG at static equilibrium. -->
      <body name="chassis" pos="0 0 0.8">
        <!-- Reference: seed Table 2, M1 = 1300 kg, J = 2000 kg m^2 (roll/yaw inertias unused). -->
        <inertial pos="0 0 0" mass="1300" diaginertia="500 2000 2000"/>
        <joint name="body_z" type="slide" axis="0 0 1"/>
        <joint name="body_pitch" type="hinge" axis="0 1 0"/>
        <geom name="chassis_body" type="box" size="1.9 0.75 0.22" pos="-0.25 0 0.12" material="body_paint"/>
        <geom name="chassis_cabin" type="box" size="0.9 0.7 0.22" pos="-0.45 0 0.5" material="glass"/>
        <site name="cg"/>
        <!-- Reference: seed Table 2, l1 = 1.0 m (CG to front), l2 = 1.5 m (CG to rear). -->
        <site name="front_suspension_top" pos="1.0 0 0"/>
        <site name="rear_suspension_top" pos="-1.5 0 0"/>
      </body>
      <!-- Unsprung masses: vertical slides at the axles. -->
      <body name="front_wheel" pos="1.0 0 0.3">
        <!-- Reference: seed Table 2, M2 = 150 kg. -->
        <inertial pos="0 0 0" mass="150" diaginertia="1 1 1"/>
        <joint name="front_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="front_tire_geom" class="wheel"/>
        <geom name="front_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="front_wheel_center"/>
      </body>
      <body name="rear_wheel" pos="-1.5 0 0.3">
        <inertial pos="0 0 0" mass="150" diaginertia="1 1 1"/>
        <joint name="rear_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="rear_tire_geom" class="wheel"/>
        <geom name="rear_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="rear_wheel_center"/>
      </body>
    </body>
    <!-- Road points: placed by the simulation loop on the road under each wheel. -->
    <body name="front_road" mocap="true" pos="1.0 0 0" childclass="vehicle">
      <geom name="front_road_marker" class="road_point"/>
      <site name="front_road_point"/>
    </body>
    <body name="rear_road" mocap="true" pos="-1.5 0 0" childclass="vehicle">
      <geom name="rear_road_marker" class="road_point"/>
      <site name="rear_road_point"/>
    </body>
  </worldbody>

  <tendon>
    <!-- Reference: seed Table 2, k1 = 20000 N/m, b1 = 1500 N s/m. springlength is the
         unloaded length, so that the spring carries the static load at equilibrium;
         build_model() computes it. -->
    <spatial name="front_suspension" class="suspension" stiffness="20000" damping="1500" springlength="0.8826">
      <site site="front_suspension_top"/>
      <site site="front_wheel_center"/>
    </spatial>
    <spatial name="rear_suspension" class="suspension" stiffness="20000" damping="1500" springlength="0.7551">
      <site site="rear_suspension_top"/>
      <site site="rear_wheel_center"/>
    </spatial>
    <!-- Reference: seed Table 2, k2 = 150000 N/m; tire damping b2 is 0 as in the seed's equations. -->
    <spatial name="front_tire" class="tire" stiffness="150000" springlength="0.3608">
      <site site="front_wheel_center"/>
      <site site="front_road_point"/>
    </spatial>
    <spatial name="rear_tire" class="tire" stiffness="150000" springlength="0.3438">
      <site site="rear_wheel_center"/>
      <site site="rear_road_point"/>
    </spatial>
  </tendon>

  <actuator>
    <!-- Force across the suspension: positive lengthens it (body up, wheel down). -->
    <general name="u_front" class="actuator" tendon="front_suspension"/>
    <general name="u_rear" class="actuator" tendon="rear_suspension"/>
  </actuator>

  <sensor>
    <framelinacc name="body_acc" objtype="site" objname="cg"/>
    <frameangacc name="body_angacc" objtype="site" objname="cg"/>
    <tendonpos name="front_travel" tendon="front_suspension"/>
    <tendonpos name="rear_travel" tendon="rear_suspension"/>
    <tendonpos name="front_tire_length" tendon="front_tire"/>
    <tendonpos name="rear_tire_length" tendon="rear_tire"/>
    <actuatorfrc name="u_front_force" actuator="u_front"/>
    <actuatorfrc name="u_rear_force" actuator="u_rear"/>
  </sensor>

  <keyframe>
    <!-- Static equilibrium on a flat road at height 0: every joint at its reference. -->
    <key name="equilibrium" qpos="0 0 0 0" qvel="0 0 0 0"
         mpos="0 0 0  1.0 0 0  -1.5 0 0" mquat="1 0 0 0  1 0 0 0  1 0 0 0"/>
  </keyframe>
</mujoco>
