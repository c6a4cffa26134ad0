# biped_envs/TEOSquat-v0 — TEO bends its knees twice in 8 s (thesis §6.4.1, Fig. 6.6).
# Everything but the `squat` section and the com_tracking reward entries is TEOBalance's
# (configs/envs/teo_balance.yaml documents those keys). Env kwargs override episode_seconds,
# reset_noise_deg, the push impulse, push_schedule (all as TEOBalance-v0) and squat.depth (kwarg `depth`).
timestep: 0.002            # s, physics step (teo.xml's own)
frame_skip: 10             # control at 50 Hz
episode_seconds: 8.0       # the thesis's 8 s
reset_noise_deg: 0.5       # uniform noise on every leg joint around the nominal pose at reset
min_normal_force_fraction: 0.05
fall_height_fraction: 0.7
fall_tilt_deg: 45.0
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
  posture: 0.0             # off: the knee bend leaves the nominal pose on purpose (still reported)
  upright: 0.5
  control: -0.1            # mean squared change of the normalized action
  alive: 1.0
  com_tracking: 2.0        # Gaussian kernel of the CoM height error (added after the balance terms)
reward_scales:
  zmp_margin: 0.03         # m
  capture_margin: 0.03     # m
  posture_deg: 10.0
  upright_deg: 10.0
  com_tracking: 0.01       # m, Gaussian width of the CoM height error
push:                      # off unless the env kwarg pushes=True
  body: pelvis
  impulse: [3.5, 8.5]      # N s (see teo_balance.yaml: below the ankle-only bound of the nominal stance)
  duration: 0.1
  interval: [2.0, 4.0]
  directions: [0.0, 360.0]
squat:
  depth: 0.025             # m, CoM height change per bend (env kwarg `depth`); must be <= the IK limit
                           # (0.0310 m over the ankles, 0.0144 m over the sole centres, with the 1 deg margin)
  com_over: ankles         # CoM held over the mid-point of the ankle axes ("ankles") or of the sole centres
  start: 0.2               # s, still before the first bend
  transition: 1.6          # s, each minimum-jerk transition (down or up)
  hold: 0.3                # s, still between transitions
  squats: 2                # bends (2 * squats transitions: down, up, ...); default ends at 7.5 s
  joint_limit_margin_deg: 1.0   # the IK pose must stay this far inside every leg joint's soft range
