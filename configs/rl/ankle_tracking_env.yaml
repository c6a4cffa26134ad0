# biped_envs/AnklePrototype-v0 task settings for training the tracking agent (env kwarg config=rl/ankle_tracking_env.yaml):
# the default file (configs/envs/ankle_prototype.yaml) with a tracking-only reward. With a clamped foot the ZMP
# is the ankle torque over the normal force, so the default ZMP terms penalize the very torque that holds a 10 deg
# lean: they reward leaving the reference. Dynamics, reference and observation are unchanged.
timestep: 0.002            # s, physics step
frame_skip: 5              # control at 100 Hz
episode_seconds: 10.0      # the thesis's test lasts 10 s
reset_noise_deg: 0.5       # uniform initial-angle noise around the reference start (track task)
balance_tilt_deg: 5.0      # uniform initial tilt per plane (balance task)
fall_deg: 20.0             # balance task: |angle| beyond this is a fall
foot_tip_deg: 10.0         # base="foot": sole tilt beyond this ends the episode
shaping_gamma: 0.99        # gamma of the zmp_shaping term (the agent's discount)
min_normal_force_fraction: 0.05   # ZMP undefined below this fraction of the weight
reference:
  amplitude_deg: 10.0      # thesis: steps between +10 and -10 deg
  period: 2.0              # s between steps (EST: the published plot's timing is not given)
  joint_lag: 1.0           # s, the roll plane's schedule lags the pitch plane's
  motor_bandwidth: 3.0     # rad/s, critically damped motor model M(s) (EST: not published; slow enough
                           # that a 20 deg step needs < the 59 N m ankle limit)
  min_jerk_duration: 1.0   # s per transition for reference="min_jerk"
  random_low_deg: [-15.0, -12.0]
  random_high_deg: [15.0, 12.0]
  # base="foot": statically stable set points only (CoM projection inside the sole: 10 kg at 1 m over a
  # 3.13 kg foot, heel 0.070 m and toe 0.175 m from the ankle, half width 0.07 m -> pitch -6.2..12.7 deg,
  # roll +-5.3 deg), with a margin
  free_foot_low_deg: [-2.5, -2.5]
  free_foot_high_deg: [7.0, 2.5]
  random_count: 5
reward_weights:
  tracking: 1.0
  zmp_margin: 0.0          # default 0.5
  zmp_outside: 0.0         # default -20
  capture_margin: 0.0       # capture-point margin kernel (0: off)
  zmp_shaping: 0.0          # potential-based shaping gamma Phi(next) - Phi(now), Phi = ZMP-margin kernel (0: off)
  control: -0.05
  alive: 0.0
reward_scales:
  tracking_deg: 10.0       # default 3: a wider kernel still has a gradient at the PID's ~6 deg errors
  zmp_margin: 0.03         # m
  capture_margin: 0.05      # m
push:
  body: pendulum
  impulse: [2.0, 6.0]      # N s, uniform per push
  duration: 0.1            # s
  interval: [2.0, 4.0]     # s between pushes
  directions: [0.0, 360.0] # deg, uniform horizontal direction
