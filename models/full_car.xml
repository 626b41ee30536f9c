<!--
  halfcar-mj: seven-DOF full car with active suspension (bounce, pitch, roll).

  Requires MuJoCo >= 3.3. Licence: MIT (as the package).
  Conventions (ISO 8855): x forward, y left, z up; pitch positive nose down,
  roll positive left side up; displacements from static equilibrium.

  Reference: the seed car (Sheykhi Kish Khale & Tourajzadeh, 2025, Table 2) on four
  corners: each axle's values split over its two wheels (75 kg, 10000 N/m,
  750 N s/m, 75000 N/m); roll inertia 470 kg m^2 and tracks 1.5 m assumed.
  halfcar_mj.model.build_model() overwrites every physical value from the
  parameter object (the one source of truth) by name through mujoco.MjSpec;
  the numbers below only let this file load on its own.

  The car is carried along +x by the mocap body "carrier". Each tire is a linear
  spring (and optional damper) tendon from the wheel centre to a mocap road point
  that the simulation loop places on the road under the wheel (a contact would
  not be a linear tire spring).
  ModelOptions(tire="contact") adds, in code (halfcar_mj.tire), a tread per corner under
  its road point: a wheel-sized cylinder in hard contact with the heightfield, on which
  this tendon then ends.
-->
<mujoco model="full car">
  <compiler angle="radian" autolimits="true"/>

  <!-- Euler (semi-implicit): its step is reproduced exactly by the analytic discretisation. -->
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
      <camera name="front" pos="7 0 1.0" xyaxes="0 1 0 -0.02 0 1" fovy="40"/>
      <!-- Sprung mass. Its frame is at the CG at static equilibrium. -->
      <body name="chassis" pos="0 0 0.8">
        <inertial pos="0 0 0" mass="1300" diaginertia="470 2000 2470"/>
        <joint name="body_z" type="slide" axis="0 0 1"/>
        <joint name="body_pitch" type="hinge" axis="0 1 0"/>
        <joint name="body_roll" type="hinge" axis="1 0 0"/>
        <geom name="chassis_body" type="box" size="1.9 0.8 0.22" pos="-0.25 0 0.12" material="body_paint"/>
        <geom name="chassis_cabin" type="box" size="0.9 0.7 0.22" pos="-0.45 0 0.5" material="glass"/>
        <site name="cg"/>
        <site name="front_left_suspension_top" pos="1.0 0.75 0"/>
        <site name="front_right_suspension_top" pos="1.0 -0.75 0"/>
        <site name="rear_left_suspension_top" pos="-1.5 0.75 0"/>
        <site name="rear_right_suspension_top" pos="-1.5 -0.75 0"/>
      </body>
      <!-- Unsprung masses: vertical slides under the suspension tops. -->
      <body name="front_left_wheel" pos="1.0 0.75 0.3">
        <inertial pos="0 0 0" mass="75" diaginertia="1 1 1"/>
        <joint name="front_left_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="front_left_tire_geom" class="wheel"/>
        <geom name="front_left_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="front_left_wheel_center"/>
      </body>
      <body name="front_right_wheel" pos="1.0 -0.75 0.3">
        <inertial pos="0 0 0" mass="75" diaginertia="1 1 1"/>
        <joint name="front_right_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="front_right_tire_geom" class="wheel"/>
        <geom name="front_right_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="front_right_wheel_center"/>
      </body>
      <body name="rear_left_wheel" pos="-1.5 0.75 0.3">
        <inertial pos="0 0 0" mass="75" diaginertia="1 1 1"/>
        <joint name="rear_left_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="rear_left_tire_geom" class="wheel"/>
        <geom name="rear_left_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="rear_left_wheel_center"/>
      </body>
      <body name="rear_right_wheel" pos="-1.5 -0.75 0.3">
        <inertial pos="0 0 0" mass="75" diaginertia="1 1 1"/>
        <joint name="rear_right_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="rear_right_tire_geom" class="wheel"/>
        <geom name="rear_right_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="rear_right_wheel_center"/>
      </body>
    </body>
    <!-- Road points: placed by the simulation loop on the road under each wheel. -->
    <body name="front_left_road" mocap="true" pos="1.0 0.75 0" childclass="vehicle">
      <geom name="front_left_road_marker" class="road_point"/>
      <site name="front_left_road_point"/>
    </body>
    <body name="front_right_road" mocap="true" pos="1.0 -0.75 0" childclass="vehicle">
      <geom name="front_right_road_marker" class="road_point"/>
      <site name="front_right_road_point"/>
    </body>
    <body name="rear_left_road" mocap="true" pos="-1.5 0.75 0" childclass="vehicle">
      <geom name="rear_left_road_marker" class="road_point"/>
      <site name="rear_left_road_point"/>
    </body>
    <body name="rear_right_road" mocap="true" pos="-1.5 -0.75 0" childclass="vehicle">
      <geom name="rear_right_road_marker" class="road_point"/>
      <site name="rear_right_road_point"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="front_left_suspension" class="suspension" stiffness="10000" damping="750" springlength="0.8826">
      <site site="front_left_suspension_top"/>
      <site site="front_left_wheel_center"/>
    </spatial>
    <spatial name="front_left_tire" class="tire" stiffness="75000" springlength="0.3608">
      <site site="front_left_wheel_center"/>
      <site site="front_left_road_point"/>
    </spatial>
    <spatial name="front_right_suspension" class="suspension" stiffness="10000" damping="750" springlength="0.8826">
      <site site="front_right_suspension_top"/>
      <site site="front_right_wheel_center"/>
    </spatial>
    <spatial name="front_right_tire" class="tire" stiffness="75000" springlength="0.3608">
      <site site="front_right_wheel_center"/>
      <site site="front_right_road_point"/>
    </spatial>
    <spatial name="rear_left_suspension" class="suspension" stiffness="10000" damping="750" springlength="0.7551">
      <site site="rear_left_suspension_top"/>
      <site site="rear_left_wheel_center"/>
    </spatial>
    <spatial name="rear_left_tire" class="tire" stiffness="75000" springlength="0.3438">
      <site site="rear_left_wheel_center"/>
      <site site="rear_left_road_point"/>
    </spatial>
    <spatial name="rear_right_suspension" class="suspension" stiffness="10000" damping="750" springlength="0.7551">
      <site site="rear_right_suspension_top"/>
      <site site="rear_right_wheel_center"/>
    </spatial>
    <spatial name="rear_right_tire" class="tire" stiffness="75000" springlength="0.3438">
      <site site="rear_right_wheel_center"/>
      <site site="rear_right_road_point"/>
    </spatial>
    <!-- Anti-roll bars: springs on x_left - x_right of each axle = track * roll -
         z_ul + z_ur (the pitch terms cancel); build_model() writes coefficients and rates. -->
    <fixed name="front_antiroll" stiffness="0">
      <joint joint="body_roll" coef="1.5"/>
      <joint joint="front_left_wheel_z" coef="-1"/>
      <joint joint="front_right_wheel_z" coef="1"/>
    </fixed>
    <fixed name="rear_antiroll" stiffness="0">
      <joint joint="body_roll" coef="1.5"/>
      <joint joint="rear_left_wheel_z" coef="-1"/>
      <joint joint="rear_right_wheel_z" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- Force across the suspension: positive lengthens it (body up, wheel down). -->
    <general name="u_front_left" class="actuator" tendon="front_left_suspension"/>
    <general name="u_front_right" class="actuator" tendon="front_right_suspension"/>
    <general name="u_rear_left" class="actuator" tendon="rear_left_suspension"/>
    <general name="u_rear_right" class="actuator" tendon="rear_right_suspension"/>
  </actuator>

  <sensor>
    <framelinacc name="body_acc" objtype="site" objname="cg"/>
    <frameangacc name="body_angacc" objtype="site" objname="cg"/>
    <tendonpos name="front_left_travel" tendon="front_left_suspension"/>
    <tendonpos name="front_left_tire_length" tendon="front_left_tire"/>
    <actuatorfrc name="u_front_left_force" actuator="u_front_left"/>
    <tendonpos name="front_right_travel" tendon="front_right_suspension"/>
    <tendonpos name="front_right_tire_length" tendon="front_right_tire"/>
    <actuatorfrc name="u_front_right_force" actuator="u_front_right"/>
    <tendonpos name="rear_left_travel" tendon="rear_left_suspension"/>
    <tendonpos name="rear_left_tire_length" tendon="rear_left_tire"/>
    <actuatorfrc name="u_rear_left_force" actuator="u_rear_left"/>
    <tendonpos name="rear_right_travel" tendon="rear_right_suspension"/>
    <tendonpos name="rear_right_tire_length" tendon="rear_right_tire"/>
    <actuatorfrc name="u_rear_right_force" actuator="u_rear_right"/>
  </sensor>

  <keyframe>
    <!-- Static equilibrium on a flat road at height 0: every joint at its reference. -->
    <key name="equilibrium" qpos="0 0 0 0 0 0 0" qvel="0 0 0 0 0 0 0"
         mpos="0 0 0  1.0 0.75 0  1.0 -0.75 0  -1.5 0.75 0  -1.5 -0.75 0" mquat="1 0 0 0  1 0 0 0  1 0 0 0  1 0 0 0  1 0 0 0"/>
  </keyframe>
</mujoco>
