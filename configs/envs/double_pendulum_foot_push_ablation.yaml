# biped_envs/DoublePendulum-v0 on the free foot, fine-tuning file for ppo-dip-balance-ablation:
# double_pendulum_foot_push_nomargin.yaml with the ZMP-stability reward weights (zmp_margin, zmp_outside, capture_margin,
# zmp_shaping) set to 0.
timestep: 0.002            # s, the thesis's sample time (§5.3)
frame_skip: 5              # control at 100 Hz (a policy step every 10 ms)
episode_seconds: 8.0       # the thesis's DIP test lasts 8 s
reset_noise_deg: 0.5
balance_tilt_deg: 5.0
free_foot_tilt_deg: 2.0    # base="foot": initial tilt of the absolute link angles (CoM within 0.034 m of the
                           # ankle's projection, inside the sole: heel 0.070 m behind, toe 0.175 m ahead)
fall_deg: 45.0             # balance task: |absolute link angle| beyond this is a fall
foot_tip_deg: 10.0
shaping_gamma: 0.995       # gamma of the zmp_shaping term (the agent's discount)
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
  # base="foot": statically stable set points only (CoM projection inside the sole: 50 kg at 1 m and 20 kg
  # 0.2 m above the hip over a 3.13 kg foot, heel 0.070 m and toe 0.175 m from the ankle -> CoM x within
  # -0.034..0.117 m on this box), with a margin of at least 0.036 m
  free_foot_low_deg: [-1.5, -10.0]
  free_foot_high_deg: [6.0, 10.0]
  random_count: 4
reward_weights:
  tracking: 1.0
  zmp_margin: 0.0           # ablation: off
  zmp_outside: 0.0          # ablation: off
  capture_margin: 0.0       # ablation: off
  zmp_shaping: 0.0          # ablation: off
  control: -0.05
  alive: 1.0                # survival bonus (not a ZMP term: kept in the ablation)
reward_scales:
  tracking_deg: 5.0         # as the main file
  zmp_margin: 0.08          # m (as the main file; unused with the weights 0)
  capture_margin: 0.08      # m
push:
  body: link1
  impulse: [5.0, 40.0]      # N s, up to the forward ankle-only bound m omega d (about 16 back, 39 forward)
  duration: 0.1
  interval: [2.0, 4.0]
  directions: [-120.0, 120.0] # deg; only the x component acts: forward up to 40, backward up to 20 N s
