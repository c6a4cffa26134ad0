<!--
  TEO ankle prototype (thesis ch. 2.3 and 4): a 2-DOF inverted pendulum on TEO's ankle.
  Authored from docs/sources.md#ankle-prototype (all figures there are EST built from TEO's ankle: docs/sources.md#teo-leg-joints to #teo-foot)
  and docs/sources.md#ankle-prototype (point mass m = 10 kg at l = 1 m above the ankle axes, joint damping k l^2).
  Joint order and height as TEO's ankle: pitch (+y) then roll (+x), intersecting 0.123 m above the sole.
  The foot is TEO's: sole 0.245 x 0.14 m, ankle axis 0.070 m from the heel, foot mass 3.13 kg.
  Lengths, masses, damping and actuator limits are overwritten at build time from the env kwargs
  (biped_envs/robots/ankle.py); the values here are the defaults.
-->
<mujoco model="teo_ankle_prototype">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.8"/>
  <!-- Rendering only (no effect on the physics): materials, lights, cameras and the visual geoms of class
       "visual". Cameras (on the foot, mode="track"): "track" (default of render(): a 3/4 front view),
       "side" (from the right, looking along +y) and "front" (looking along -x). -->
  <visual>
    <global offwidth="960" offheight="720" azimuth="150" elevation="-15"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
    <quality shadowsize="4096"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5" width="512" height="512"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.1 0.12 0.18" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true" reflectance="0.1"/>
    <material name="leg" rgba="0.86 0.87 0.9 1" specular="0.4" shininess="0.4"/>
    <material name="joint" rgba="0.18 0.19 0.22 1" specular="0.3"/>
    <material name="foot" rgba="0.95 0.55 0.12 1" specular="0.3"/>
    <material name="ft_sensor" rgba="0.7 0.15 0.15 1" specular="0.5"/>
  </asset>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>
    <joint damping="0.1" armature="0"/>
    <!-- visual-only geoms: group 2, no contacts, no mass (the foot's inertia comes from its other geoms);
         rgba back to MuJoCo's internal default so that the material's colour applies -->
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" mass="0" rgba="0.5 0.5 0.5 1"/>
    </default>
  </default>
  <worldbody>
    <light name="key" pos="0.5 -1.5 2.5" dir="-0.3 1 -1.6" castshadow="true"/>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" diffuse="0.35 0.35 0.35" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.05" contype="1" conaffinity="1" material="grid"/>
    <!-- force plate under the foot (visual, red: the sole force/torque sensor of the clamped foot) -->
    <geom name="force_plate_visual" class="visual" type="box" pos="0.0525 0 -0.004" size="0.2 0.15 0.0045" material="ft_sensor"/>
    <body name="foot" pos="0 0 0">
      <camera name="track" mode="track" pos="1.612 -1.094 0.9754" xyaxes="0.5736 0.8192 0 -0.1703 0.1193 0.9781" fovy="45"/>
      <camera name="side" mode="track" pos="0.05 -2.097 0.6799" xyaxes="1 0 0 0 0.05234 0.9986" fovy="45"/>
      <camera name="front" mode="track" pos="2.147 0 0.6799" xyaxes="0 1 0 -0.05234 0 0.9986" fovy="45"/>
      <!-- sole box: 0.245 x 0.14, 0.03 thick; its centre 0.0525 m ahead of the ankle axis -->
      <geom name="sole" type="box" pos="0.0525 0 0.015" size="0.1225 0.07 0.015" mass="2.5"
            contype="1" conaffinity="1" friction="1 0.005 0.0001" rgba="0.25 0.25 0.3 1"/>
      <geom name="ankle_block" type="box" pos="0 0 0.075" size="0.04 0.05 0.045" mass="0.63" rgba="0.5 0.5 0.55 1"/>
      <site name="sole" pos="0.0525 0 0" size="0.01"/>
      <!-- foot plate on the sole -->
      <geom name="foot_visual" class="visual" type="box" pos="0.0525 0 0.0315" size="0.12 0.068 0.0015" material="foot"/>
      <body name="ankle_pitch_link" pos="0 0 0.123">
        <joint name="ankle_pitch" type="hinge" axis="0 1 0" range="-0.40317 0.44331"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1e-5"/>
        <!-- pitch-axis housing (visual, EST size) -->
        <geom name="pitch_housing_visual" class="visual" type="cylinder" fromto="0 -0.065 0 0 0.065 0" size="0.032" material="joint"/>
        <body name="pendulum" pos="0 0 0">
          <joint name="ankle_roll" type="hinge" axis="1 0 0" range="-0.34732 0.34732"/>
          <inertial pos="0 0 1.0" mass="10" diaginertia="1e-4 1e-4 1e-4"/>
          <!-- roll-axis housing (visual, EST size) -->
          <geom name="roll_housing_visual" class="visual" type="cylinder" fromto="-0.06 0 0 0.06 0 0" size="0.028" material="leg"/>
          <geom name="rod" type="capsule" fromto="0 0 0 0 0 1.0" size="0.012" mass="0" rgba="0.86 0.87 0.9 1"/>
          <geom name="bob" type="sphere" pos="0 0 1.0" size="0.06" mass="0" rgba="0.8 0.3 0.2 1"/>
          <site name="tip" pos="0 0 1.0" size="0.01"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- normalized control: ctrl in [-1, 1]; torque mode: tau = gear * ctrl (gear = torque limit, N m) -->
    <motor name="ankle_pitch" joint="ankle_pitch" gear="59.43" ctrlrange="-1 1"/>
    <motor name="ankle_roll" joint="ankle_roll" gear="49.70" ctrlrange="-1 1"/>
  </actuator>
  <sensor>
    <jointpos name="ankle_pitch_pos" joint="ankle_pitch"/>
    <jointpos name="ankle_roll_pos" joint="ankle_roll"/>
    <jointvel name="ankle_pitch_vel" joint="ankle_pitch"/>
    <jointvel name="ankle_roll_vel" joint="ankle_roll"/>
    <!-- force plate under the clamped foot (base="fixed"): wrench from the world on the foot, at the sole centre -->
    <force name="sole_force" site="sole"/>
    <torque name="sole_torque" site="sole"/>
    <!-- floor contact of the free foot (base="foot"): world-frame net force and torque about the returned point -->
    <contact name="foot_contact" geom1="floor" body2="foot" data="found force torque pos" reduce="netforce" num="1"/>
    <framepos name="sole_pos" objtype="site" objname="sole"/>
    <framexaxis name="sole_xaxis" objtype="site" objname="sole"/>
    <framezaxis name="sole_zaxis" objtype="site" objname="sole"/>
    <!-- whole-body CoM and its velocity (the foot is the root body): the capture point xi = c + cdot / omega -->
    <subtreecom name="com" body="foot"/>
    <subtreelinvel name="com_vel" body="foot"/>
  </sensor>
</mujoco>
