# biped_envs/DoublePendulum-v0 — task settings (env kwargs override the physical parameters).
timestep: 0.002            # s, the thesis's sample time (§5.3)
frame_skip: 1              # control at 500 Hz, as the thesis
episode_seconds: 8.0       # the thesis's DIP test lasts 8 s
reset_noise_deg: 0.5
balance_tilt_deg: 5.0
fall_deg: 45.0             # balance task: |absolute link angle| beyond this is a fall
foot_tip_deg: 10.0
min_normal_force_fraction: 0.05
reference:
  # thesis §5.3: smooth references, ankle between -27 and -10 deg, hip between -17 and -10 deg, 8 s.
  # The published curves are not given: minimum-jerk transitions between those set points.
  smooth_ankle_deg: [-10.0, -27.0, -10.0, -27.0, -10.0]
  smooth_hip_deg: [-10.0, -17.0, -10.0, -17.0, -10.0]
  smooth_times: [0.5, 2.5, 4.5, 6.5]
  min_jerk_duration: 1.5
  amplitude_deg: 10.0
  period: 2.0
  joint_lag: 0.0
  motor_bandwidth: 6.0
  random_low_deg: [-20.0, -20.0]
  random_high_deg: [20.0, 20.0]
  random_count: 4
reward_weights:
  tracking: 1.0
  zmp_margin: 0.5
  zmp_outside: -20.0
  control: -0.05
  alive: 0.0
reward_scales:
  tracking_deg: 3.0
  zmp_margin: 0.03
push:
  body: link1
  impulse: [10.0, 30.0]
  duration: 0.1
  interval: [2.0, 4.0]
  directions: [0.0, 360.0] # deg; only the x component acts on the sagittal pendulum
