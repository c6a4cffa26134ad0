# Domain randomization preset "mild" (biped_envs/randomization.py; sources: docs/sources.md#domain-randomization).
# Every range is drawn uniformly once per episode at reset; keys left out are not randomized.
#
# Model ranges: MuJoCo Playground's locomotion randomizers (google-deepmind/mujoco_playground,
# mujoco_playground/_src/locomotion/berkeley_humanoid/randomize.py and go1/randomize.py, `domain_randomize`):
# floor friction U(0.4, 1.0), link masses *U(0.9, 1.1), torso mass +U(-1, 1) kg, torso CoM +U(-0.05, 0.05) m (Go1),
# armature *U(1.0, 1.05), joint friction loss *U(0.9, 1.1) (applied here to the joints' viscous damping).
friction: [0.4, 1.0]
mass_scale: [0.9, 1.1]
base_mass: [-1.0, 1.0]
com_offset: [-0.05, 0.05]
damping_scale: [0.9, 1.1]
armature_scale: [1.0, 1.05]
# Actuator strength: +-10 % (half the [0.8, 1.2] motor-strength / stiffness multipliers of the legged_gym
# family that humanoid-gym builds on; EST, neither anchor publishes a mild value).
actuator_strength: [0.9, 1.1]
# Action delay: humanoid-gym (roboterax/humanoid-gym, humanoid/envs/custom/humanoid_config.py, domain_rand)
# mixes up to action_delay = 0.5 of the previous action into each command, a lag of up to about one
# control step; here an integer delay of 0 or 1 control step.
action_delay: [0, 1]
# Sensor noise: humanoid-gym's uniform observation noise, noise_scales * noise_level 0.6
# (dof_pos 0.05 -> 0.03 rad, dof_vel 0.5 -> 0.3 rad/s, ang_vel 0.1 -> 0.06 rad/s, quat 0.03 -> 0.018,
# lin_vel 0.05 -> 0.03 m/s).
sensor_noise:
  q: 0.03
  qd: 0.3
  gyro: 0.06
  gravity: 0.018
  com_vel: 0.03
# Pushes: humanoid-gym's push_interval_s = 4 and max_push_vel_xy = 0.2 m/s (a velocity change of the robot
# up to 0.2 m/s every 4 s; impulse = total mass * velocity).
push:
  interval: [4.0, 4.0]
  velocity: [0.0, 0.2]
