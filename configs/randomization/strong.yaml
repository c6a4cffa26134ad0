# Domain randomization preset "strong" (biped_envs/randomization.py; sources: docs/sources.md#domain-randomization).
# The widest published range of the two anchors for each parameter.
#
# Friction: humanoid-gym friction_range [0.1, 2.0] (roboterax/humanoid-gym, humanoid/envs/custom/humanoid_config.py).
friction: [0.1, 2.0]
# Link masses: Playground's *U(0.9, 1.1) doubled to *U(0.8, 1.2) (EST); base mass: humanoid-gym
# added_mass_range [-5, 5] kg on the base link.
mass_scale: [0.8, 1.2]
base_mass: [-5.0, 5.0]
# CoM: Playground's torso CoM jitter +U(-0.05, 0.05) m (the anchors' widest).
com_offset: [-0.05, 0.05]
# Joint damping / armature: Playground G1's joint friction loss *U(0.5, 2.0)
# (mujoco_playground/_src/locomotion/g1/randomize.py); armature *U(1.0, 1.05) widened to *U(1.0, 1.2) (EST).
damping_scale: [0.5, 2.0]
armature_scale: [1.0, 1.2]
# Actuator strength: the legged_gym-family motor strength / PD stiffness multiplier [0.8, 1.2].
actuator_strength: [0.8, 1.2]
# Action delay: up to 2 control steps (twice the mild delay, EST).
action_delay: [0, 2]
# Sensor noise: Playground's joystick noise_config (level 1.0): joint_pos 0.03 rad, joint_vel 1.5 rad/s,
# gyro 0.2 rad/s, gravity 0.05, linvel 0.1 m/s (uniform).
sensor_noise:
  q: 0.03
  qd: 1.5
  gyro: 0.2
  gravity: 0.05
  com_vel: 0.1
# Pushes: Playground's joystick push_config: interval U(5, 10) s, velocity kick U(0.1, 2.0) m/s.
push:
  interval: [5.0, 10.0]
  velocity: [0.1, 2.0]
