<!--
  The lower body as a double inverted pendulum in the sagittal plane (thesis ch. 2.4 and 5, docs/sources.md#double-pendulum).
  Ankle and hip hinges about +y; point masses m1 = 50 kg at l1 = 1 m (the hip) and m2 = 20 kg at
  l2 = 0.2 m above the hip; joint damping k = 0.1 N m s; g = 9.8. The hip joint is relative
  (theta2_abs = ankle + hip). The foot is TEO's (docs/sources.md#teo-foot: sole 0.245 x 0.14 m, ankle axis
  0.070 m from the heel, 0.123 m above the sole, foot 3.13 kg), clamped to the ground with a force plate under it
  (base="fixed") or standing free on the floor (base="foot": a free joint is added at build time).
  Masses, lengths, damping, gravity and actuators are overwritten at build time from env kwargs
  (biped_envs/robots/dip.py); the values here are the defaults.
-->
<mujoco model="double_inverted_pendulum">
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
      <camera name="track" mode="track" pos="1.933 -1.318 1.169" xyaxes="0.5736 0.8192 0 -0.1703 0.1193 0.9781" fovy="45"/>
      <camera name="side" mode="track" pos="0.05 -2.497 0.8108" xyaxes="1 0 0 0 0.05234 0.9986" fovy="45"/>
      <camera name="front" mode="track" pos="2.547 0 0.8108" xyaxes="0 1 0 -0.05234 0 0.9986" fovy="45"/>
      <!-- sole box: 0.245 x 0.14, 0.03 thick; its centre 0.0525 m ahead of the ankle axis. It collides with the
           floor only when the foot stands free (base="foot"): a clamped foot is welded to the world -->
      <geom name="sole" type="box" pos="0.0525 0 0.015" size="0.1225 0.07 0.015" mass="2.5"
            contype="1" conaffinity="1" friction="1 0.005 0.0001" rgba="0.25 0.25 0.3 1"/>
      <geom name="ankle_block" type="box" pos="0 0 0.075" size="0.04 0.05 0.045" mass="0.63" rgba="0.5 0.5 0.55 1"/>
      <site name="sole" pos="0.0525 0 0" size="0.01"/>
      <!-- foot plate on the sole -->
      <geom name="foot_visual" class="visual" type="box" pos="0.0525 0 0.0315" size="0.12 0.068 0.0015" material="foot"/>
      <body name="link1" pos="0 0 0.123">
        <joint name="ankle" type="hinge" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 1.0" mass="50" diaginertia="1e-4 1e-4 1e-4"/>
        <!-- ankle-axis housing (visual, EST size) -->
        <geom name="ankle_housing_visual" class="visual" type="cylinder" fromto="0 -0.065 0 0 0.065 0" size="0.035" material="joint"/>
        <geom name="shank" type="capsule" fromto="0 0 0 0 0 1.0" size="0.02" mass="0" rgba="0.86 0.87 0.9 1"/>
        <geom name="hip_mass" type="sphere" pos="0 0 1.0" size="0.08" mass="0" rgba="0.12 0.25 0.5 1"/>
        <body name="link2" pos="0 0 1.0">
          <joint name="hip" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
          <inertial pos="0 0 0.2" mass="20" diaginertia="1e-4 1e-4 1e-4"/>
          <!-- hip-axis housing (visual, EST size) -->
          <geom name="hip_housing_visual" class="visual" type="cylinder" fromto="0 -0.1 0 0 0.1 0" size="0.03" material="joint"/>
          <geom name="trunk" type="capsule" fromto="0 0 0 0 0 0.2" size="0.02" mass="0" rgba="0.2 0.4 0.72 1"/>
          <geom name="trunk_mass" type="sphere" pos="0 0 0.2" size="0.07" mass="0" rgba="0.2 0.4 0.72 1"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="ankle" joint="ankle" gear="800" ctrlrange="-1 1"/>
    <motor name="hip" joint="hip" gear="300" ctrlrange="-1 1"/>
  </actuator>
  <sensor>
    <jointpos name="ankle_pos" joint="ankle"/>
    <jointpos name="hip_pos" joint="hip"/>
    <jointvel name="ankle_vel" joint="ankle"/>
    <jointvel name="hip_vel" joint="hip"/>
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
