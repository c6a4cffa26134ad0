# biped_envs/HOAP3Walk-v0 — walking task settings (env kwargs override the plan and gait scalars).
timestep: 0.002            # s, physics step (hoap3.xml's own)
frame_skip: 5              # control and pattern period 10 ms
reset_noise_deg: 0.2       # uniform noise on every leg joint around the start pose at reset
min_normal_force_fraction: 0.05
# footstep plan (the thesis's HOAP-3 walk, §6.4.2: 12 steps of 8 cm, preview 0.75 s, 18 s)
steps: 12
step_length: 0.08          # m per step (the centre between the feet advances this much)
step_width: 0.088          # m between the sole centres (hips 0.078 m apart + 2 x 5 mm sole offset)
step_height: 0.015         # m swing apex (EST)
lateral: 0.0
turn_deg: 0.0
zmp_point_x: 0.0           # ZMP rest point relative to the sole centre along the foot (m)
# CoM height of the cart-table model. The thesis uses 0.32 m, but HOAP-3's CoM is only 0.302 m above the soles
# with straight legs; 0.27 m keeps both knees bent >= 45 deg through 8 cm steps. The thesis-walk reproduction and
# paper-torso walk at 0.28 m (agents/experiments/reproduce/walk.py walking_height: the highest with knees >= 20 deg).
com_height: 0.27
preview_time: 0.75
single_support: 0.8        # s; with 0.4 s double support, 1 s holds: 12 steps + the closing step = 18.0 s
double_support: 0.4
initial_hold: 1.0          # s before the first transfer (raised to the preview time if shorter)
final_hold: 1.0
episode_extra: 0.0         # s beyond the plan's end (env kwarg episode_seconds replaces the total)
min_knee_deg: 20.0         # the pattern's leg IK must keep both knees bent at least this much (the thesis walk's
                           # own criterion; a 4-step grid walked every plan with knees >= 23.7 deg and fell at 16-17 deg)
max_knee_deg: 85.0         # ... and at most this much: the grid walked every plan up to 80.6 deg and fell at 97 deg
                           # (com_height 0.25 m, a crouch the knee servos' 4.5 N m cannot carry)
joint_limit_tolerance_deg: 0.0   # how far (deg) the pattern's joints may pass the joint ranges (targets clipped)
# Servo gains for walking: x2 the HOAP-3 builder's estimated kp and kv (same kv/kp lag of 20 ms); with the
# builder's gains the swing-side sag of the stance hip roll tips the robot at the first full stride.
servo_kp_scale: 2.0
servo_kv_scale: 2.0
servo_interpolation: hold  # servo targets over a control step: hold (a staircase) or linear (ramped from the last)
torque_scale: 1.0          # on the manual's peak allowable torques (Table 6.5-1)
fall_height_fraction: 0.7  # fall: pelvis below this fraction of its start height
fall_tilt_deg: 30.0
fall_on_contact: true
reward_weights:
  progress: 100.0          # per metre of CoM advance along the plan
  zmp_margin: 1.0
  zmp_outside: -20.0
  capture_margin: 0.5
  control: -0.1
  alive: 1.0
reward_scales:
  zmp_margin: 0.01         # m
  capture_margin: 0.01     # m
push:
  body: pelvis
  impulse: [0.2, 0.5]      # N s
  duration: 0.1
  interval: [2.0, 4.0]
  directions: [0.0, 360.0]
