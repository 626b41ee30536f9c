<!--
  halfcar-mj: roll-plane half car with active suspension (bounce and roll).

  Requires MuJoCo >= 3.3. Licence: MIT (as the package).
  Conventions (ISO 8855): x forward, y left, z up; pitch positive nose down,
  roll positive left side up; displacements from static equilibrium.

  Reference: the seed car (Sheykhi Kish Khale & Tourajzadeh, 2025, Table 2) seen in
  the roll plane: m_s = 1300 kg, per side 150 kg, 20000 N/m, 1500 N s/m, 150000 N/m;
  roll inertia 470 kg m^2 and track 1.5 m assumed (the seed gives none).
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
<mujoco model="roll car">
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
      <camera name="front" pos="7 0 1.0" xyaxes="0 1 0 -0.02 0 1" fovy="40"/>
      <camera name="side" pos="-0.25 -6.5 0.95" xyaxes="1 0 0 0 0.03 1" fovy="40"/>
      <camera name="chase" pos="-7.5 -4.5 2.8" xyaxes="0.5145 -0.8575 0 0.2 0.12 0.97" fovy="40"/>
      <!-- Sprung mass. Its frame is at the CG at static equilibrium. -->
      <body name="chassis" pos="0 0 0.8">
        <inertial pos="0 0 0" mass="1300" diaginertia="470 470 470"/>
        <joint name="body_z" type="slide" axis="0 0 1"/>
        <joint name="body_roll" type="hinge" axis="1 0 0"/>
        <geom name="chassis_body" type="box" size="0.6 0.8 0.22" pos="0 0 0.12" material="body_paint"/>
        <geom name="chassis_cabin" type="box" size="0.5 0.7 0.22" pos="0 0 0.5" material="glass"/>
        <site name="cg"/>
        <site name="left_suspension_top" pos="0 0.75 0"/>
        <site name="right_suspension_top" pos="0 -0.75 0"/>
      </body>
      <!-- Unsprung masses: vertical slides under the suspension tops. -->
      <body name="left_wheel" pos="0 0.75 0.3">
        <inertial pos="0 0 0" mass="150" diaginertia="1 1 1"/>
        <joint name="left_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="left_tire_geom" class="wheel"/>
        <geom name="left_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="left_wheel_center"/>
      </body>
      <body name="right_wheel" pos="0 -0.75 0.3">
        <inertial pos="0 0 0" mass="150" diaginertia="1 1 1"/>
        <joint name="right_wheel_z" type="slide" axis="0 0 1"/>
        <geom name="right_tire_geom" class="wheel"/>
        <geom name="right_hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="right_wheel_center"/>
      </body>
    </body>
    <!-- Road points: placed by the simulation loop on the road under each wheel. -->
    <body name="left_road" mocap="true" pos="0 0.75 0" childclass="vehicle">
      <geom name="left_road_marker" class="road_point"/>
      <site name="left_road_point"/>
    </body>
    <body name="right_road" mocap="true" pos="0 -0.75 0" childclass="vehicle">
      <geom name="right_road_marker" class="road_point"/>
      <site name="right_road_point"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="left_suspension" class="suspension" stiffness="20000" damping="1500" springlength="0.8188">
      <site site="left_suspension_top"/>
      <site site="left_wheel_center"/>
    </spatial>
    <spatial name="left_tire" class="tire" stiffness="150000" springlength="0.3523">
      <site site="left_wheel_center"/>
      <site site="left_road_point"/>
    </spatial>
    <spatial name="right_suspension" class="suspension" stiffness="20000" damping="1500" springlength="0.8188">
      <site site="right_suspension_top"/>
      <site site="right_wheel_center"/>
    </spatial>
    <spatial name="right_tire" class="tire" stiffness="150000" springlength="0.3523">
      <site site="right_wheel_center"/>
      <site site="right_road_point"/>
    </spatial>
    <!-- Anti-roll bar: a spring on x_left - x_right = track * roll - z_ul + z_ur;
         build_model() writes its coefficient (track) and rate. -->
    <fixed name="antiroll" stiffness="0">
      <joint joint="body_roll" coef="1.5"/>
      <joint joint="left_wheel_z" coef="-1"/>
      <joint joint="right_wheel_z" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- Force across the suspension: positive lengthens it (body up, wheel down). -->
    <general name="u_left" class="actuator" tendon="left_suspension"/>
    <general name="u_right" class="actuator" tendon="right_suspension"/>
  </actuator>

  <sensor>
    <framelinacc name="body_acc" objtype="site" objname="cg"/>
    <frameangacc name="body_angacc" objtype="site" objname="cg"/>
    <tendonpos name="left_travel" tendon="left_suspension"/>
    <tendonpos name="left_tire_length" tendon="left_tire"/>
    <actuatorfrc name="u_left_force" actuator="u_left"/>
    <tendonpos name="right_travel" tendon="right_suspension"/>
    <tendonpos name="right_tire_length" tendon="right_tire"/>
    <actuatorfrc name="u_right_force" actuator="u_right"/>
  </sensor>

  <keyframe>
    <!-- Static equilibrium on a flat road at height 0: every joint at its reference. -->
    <key name="equilibrium" qpos="0 0 0 0" qvel="0 0 0 0"
         mpos="0 0 0  0 0.75 0  0 -0.75 0" mquat="1 0 0 0  1 0 0 0  1 0 0 0"/>
  </keyframe>
</mujoco>
