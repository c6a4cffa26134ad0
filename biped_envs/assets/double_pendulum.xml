<!--
  The lower body as a double inverted pendulum in the sagittal plane (thesis ch. 2.4 and 5, SPEC §3).
  Ankle and hip hinges about +y; point masses m1 = 50 kg at l1 = 1 m (the hip) and m2 = 20 kg at
  l2 = 0.2 m above the hip; joint damping k = 0.1 N m s; g = 9.8. The hip joint is relative
  (theta2_abs = ankle + hip). The foot is TEO's (robots.md §1.6: sole 0.245 x 0.14 m, ankle axis
  0.070 m from the heel, 0.123 m above the sole), clamped to the ground with a force plate under it.
  Masses, lengths, damping, gravity and actuators are overwritten at build time from env kwargs
  (biped_envs/robots/dip.py); the values here are the defaults.
-->
<mujoco model="double_inverted_pendulum">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.8"/>
  <visual><global offwidth="960" offheight="720"/></visual>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>
    <joint damping="0.1" armature="0"/>
  </default>
  <worldbody>
    <light name="key" pos="0.5 -1.5 2.5" dir="-0.3 1 -1.6"/>
    <geom name="floor" type="plane" size="3 3 0.05" contype="1" conaffinity="1" rgba="0.35 0.4 0.45 1"/>
    <camera name="side" pos="0.3 -3.2 0.8" xyaxes="1 0 0 0 0.26 0.97"/>
    <body name="foot" pos="0 0 0">
      <geom name="sole" type="box" pos="0.0525 0 0.015" size="0.1225 0.07 0.015" mass="2.5" rgba="0.25 0.25 0.3 1"/>
      <geom name="ankle_block" type="box" pos="0 0 0.075" size="0.04 0.05 0.045" mass="0.63" rgba="0.5 0.5 0.55 1"/>
      <site name="sole" pos="0.0525 0 0" size="0.01"/>
      <body name="link1" pos="0 0 0.123">
        <joint name="ankle" type="hinge" axis="0 1 0" range="-1.2 1.2"/>
        <inertial pos="0 0 1.0" mass="50" diaginertia="1e-4 1e-4 1e-4"/>
        <geom name="shank" type="capsule" fromto="0 0 0 0 0 1.0" size="0.02" mass="0"/>
        <geom name="hip_mass" type="sphere" pos="0 0 1.0" size="0.08" mass="0" rgba="0.3 0.4 0.8 1"/>
        <body name="link2" pos="0 0 1.0">
          <joint name="hip" type="hinge" axis="0 1 0" range="-1.5 1.5"/>
          <inertial pos="0 0 0.2" mass="20" diaginertia="1e-4 1e-4 1e-4"/>
          <geom name="trunk" type="capsule" fromto="0 0 0 0 0 0.2" size="0.02" mass="0"/>
          <geom name="trunk_mass" type="sphere" pos="0 0 0.2" size="0.07" mass="0" rgba="0.8 0.3 0.2 1"/>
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
    <force name="sole_force" site="sole"/>
    <torque name="sole_torque" site="sole"/>
    <framepos name="sole_pos" objtype="site" objname="sole"/>
    <framexaxis name="sole_xaxis" objtype="site" objname="sole"/>
    <framezaxis name="sole_zaxis" objtype="site" objname="sole"/>
    <subtreecom name="com" body="foot"/>
  </sensor>
</mujoco>
