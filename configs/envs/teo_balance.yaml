# biped_envs/TEOBalance-v0 — task settings (env kwargs override episode_seconds, reset_noise_deg, action_mode, the push impulse;
# push_schedule replaces the random pushes by deterministic ones of push.duration).
timestep: 0.002            # s, physics step (teo.xml's own)
frame_skip: 10             # control at 50 Hz
episode_seconds: 10.0
reset_noise_deg: 0.5       # uniform noise on every leg joint around the nominal pose at reset
min_normal_force_fraction: 0.05   # a foot's CoP (and the net ZMP) is undefined below this fraction of m g
fall_height_fraction: 0.7  # fall: pelvis height below this fraction of its nominal standing height
fall_tilt_deg: 45.0        # fall: pelvis tilt from the vertical beyond this
fall_on_contact: true      # fall: floor contact of a non-foot body (teo.xml *_floor_contact sensors)
action_mode: nominal       # servo targets = nominal pose + action_scale * action (env kwarg action_mode; "range":
                           # the actuator's own mid-range + half-range * action)
action_scale: 0.5          # rad per unit action around the nominal pose (targets clipped to the joint range)
joint_speed_limit: motor   # rate limit on the servo targets, max change limit * dt per control step: "motor"
                           # (nominal motor speed / gear ratio, DM motores-protecciones-piernas.csv, CF ratios),
                           # "software" (50 deg/s, CF common-ipos.ini maxVel) or "off"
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
  # N s, uniform per push (env kwarg push_impulse overrides). The ankle-only bound J_max = m omega d (docs/sources.md#capture-point;
  # m = 55.9 kg, omega = sqrt(g / 0.853 m) = 3.39 1/s, d = CoM projection to the sole edge in the nominal
  # stance: 0.168 m +x, 0.077 m -x, 0.20 m +-y) is 31.8 / 14.6 / 38.0 / 37.2 N s (+x / -x / +y / -y)
  # (agents.experiments.push_sweep.ankle_only_bounds). Pushes come from any direction, so the default range is
  # [0.24, 0.58] x the smallest bound (-x, 14.6 N s). The former default [10, 30] N s exceeds the -x bound
  # (and the -x recoverable 17.5 N s of the balance controller) for most of its range.
  impulse: [3.5, 8.5]
  duration: 0.1            # s
  interval: [2.0, 4.0]     # s between pushes (the first one after that long too)
  directions: [0.0, 360.0] # deg, uniform horizontal direction
