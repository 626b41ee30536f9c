<!--
  halfcar-mj: quarter car with active suspension.

  Requires MuJoCo >= 3.3. Licence: MIT (as the package).
  Conventions (ISO 8855): x forward, y left, z up; pitch positive nose down,
  roll positive left side up; displacements from static equilibrium.

  Reference: MathWorks, "Robust Control of an Active Suspension": mb = 300 kg,
  mw = 60 kg, ks = 16000 N/m, bs = 1000 N s/m, kt = 190000 N/m.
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
<mujoco model="quarter car">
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
      <!-- Sprung mass. Its frame is at the CG at static equilibrium. -->
      <body name="chassis" pos="0 0 0.8">
        <inertial pos="0 0 0" mass="300" diaginertia="1 1 1"/>
        <joint name="body_z" type="slide" axis="0 0 1"/>
        <geom name="chassis_body" type="box" size="0.5 0.45 0.2" pos="0 0 0.1" material="body_paint"/>
        <site name="cg"/>
        <site name="suspension_top" pos="0 0 0"/>
      </body>
      <!-- Unsprung masses: vertical slides under the suspension tops. -->
      <body name="wheel" pos="0 0 0.3">
        <inertial pos="0 0 0" mass="60" diaginertia="1 1 1"/>
        <joint name="wheel_z" type="slide" axis="0 0 1"/>
        <geom name="tire_geom" class="wheel"/>
        <geom name="hub_geom" class="hub"/>
        <!-- Suspension bottom, tire top and wheel centre are one point. -->
        <site name="wheel_center"/>
      </body>
    </body>
    <!-- Road points: placed by the simulation loop on the road under each wheel. -->
    <body name="road" mocap="true" pos="0 0 0" childclass="vehicle">
      <geom name="road_marker" class="road_point"/>
      <site name="road_point"/>
    </body>
  </worldbody>

  <tendon>
    <spatial name="suspension" class="suspension" stiffness="16000" damping="1000" springlength="0.6839">
      <site site="suspension_top"/>
      <site site="wheel_center"/>
    </spatial>
    <spatial name="tire" class="tire" stiffness="190000" springlength="0.3186">
      <site site="wheel_center"/>
      <site site="road_point"/>
    </spatial>
  </tendon>

  <actuator>
    <!-- Force across the suspension: positive lengthens it (body up, wheel down). -->
    <general name="u" class="actuator" tendon="suspension"/>
  </actuator>

  <sensor>
    <framelinacc name="body_acc" objtype="site" objname="cg"/>
    <frameangacc name="body_angacc" objtype="site" objname="cg"/>
    <tendonpos name="travel" tendon="suspension"/>
    <tendonpos name="tire_length" tendon="tire"/>
    <actuatorfrc name="u_force" actuator="u"/>
  </sensor>

  <keyframe>
    <!-- Static equilibrium on a flat road at height 0: every joint at its reference. -->
    <key name="equilibrium" qpos="0 0" qvel="0 0"
         mpos="0 0 0  0 0 0" mquat="1 0 0 0  1 0 0 0"/>
  </keyframe>
</mujoco>
