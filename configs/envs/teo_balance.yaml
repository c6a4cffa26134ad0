# biped_envs/TEOBalance-v0 — task settings (env kwargs override episode_seconds, reset_noise_deg, the push impulse).
timestep: 0.002            # s, physics step (teo.xml's own)
frame_skip: 10             # control at 50 Hz
episode_seconds: 10.0
reset_noise_deg: 0.5       # uniform noise on every leg joint around the nominal pose at reset
min_normal_force_fraction: 0.05   # a foot's CoP (and the net ZMP) is undefined below this fraction of m g
fall_height_fraction: 0.7  # fall: pelvis height below this fraction of its nominal standing height
fall_tilt_deg: 45.0        # fall: pelvis tilt from the vertical beyond this
fall_on_contact: true      # fall: floor contact of a non-foot body (teo.xml *_floor_contact sensors)
reward_weights:
  zmp_margin: 1.0
  zmp_outside: -20.0
  capture_margin: 0.5
  posture: 0.5
  upright: 0.5
  control: -0.1            # mean squared change of the normalized action
  alive: 1.0
reward_scales:
  zmp_margin: 0.03         # m
  capture_margin: 0.03     # m
  posture_deg: 10.0        # Gaussian width of the joint deviation from the nominal pose
  upright_deg: 10.0        # Gaussian width of the pelvis tilt
push:
  body: pelvis
  impulse: [10.0, 30.0]    # N s, uniform per push (env kwarg push_impulse overrides)
  duration: 0.1            # s
  interval: [2.0, 4.0]     # s between pushes (the first one after that long too)
  directions: [0.0, 360.0] # deg, uniform horizontal direction
