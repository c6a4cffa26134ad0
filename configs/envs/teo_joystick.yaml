# biped_envs/TEOJoystick-v0 — walking on velocity commands: the settings of configs/envs/teo_walk.yaml (its
# plan is only the start stance and the construction checks' gait), the command process and the joystick rewards.
timestep: 0.002            # s, physics step (teo.xml's own)
frame_skip: 5              # control and pattern period 10 ms
reset_noise_deg: 0.2       # uniform noise on every leg joint around the start pose at reset
min_normal_force_fraction: 0.05
# footstep plan (10 steps of 0.15 m)
steps: 10
step_length: 0.15          # m per step (the centre between the feet advances this much)
step_width: 0.257          # m between the sole centres (TEO's standing stance)
step_height: 0.02          # m swing apex (EST)
lateral: 0.0
turn_deg: 0.0
# ZMP rest point relative to the sole centre along the foot (m): under the ankle (0.07 m from the heel of the
# 0.245 m sole), so the shanks need not lean forward past the ankle-pitch limit (-23.1 deg) to hold the CoM there.
zmp_point_x: -0.0525
# ... and 0.04 m towards the mid-line of the 0.14 m wide sole (0.03 m inside its inner edge; sole size from
# roboticslab-uc3m gait-experiments stableGait): the measured ZMP of the 56 kg robot overshoots the cart-table sway
# outward, and a narrower sway keeps the hip rolls well inside their small ranges (-14.2...12.5 deg). With zmp-preview
# (seed 0, rigid arms): inset 0 walked with 0.34 % of the single-support samples on the outer sole edge, 0.04 m none
# (min margin 20 mm); with the arms on their servos (the 28-joint model) 0.04 m keeps one lift-off sample on the edge
# and the 5th percentile at 34 mm, inset 0 18.7 mm (README, TEO walk).
zmp_inset: 0.04
# CoM height of the cart-table model: TEO's nominal stance has its CoM 0.853 m above the soles.
com_height: 0.844
preview_time: 1.6          # s (Kajita 2003: 1.6 s at z_c 0.814 m)
single_support: 0.8        # s
double_support: 0.4
initial_hold: 1.6          # s before the first transfer (at least the preview time)
final_hold: 1.0
episode_extra: 0.0
episode_seconds: 20.0      # s per episode (env kwarg)
min_knee_deg: 5.0          # the pattern's leg IK must keep both knees bent at least this much
# 0.15 m steps with flat soles at a constant CoM height need the ankle pitch past its -23.1 deg soft limit when
# the rear foot lifts: -26.5 deg at com_height 0.844 m (2 cm swing apex; worst in the closing step). A lower CoM bends
# the knees more and needs more dorsiflexion (-29.8 deg at 0.835 m, -34.7 at 0.82, -40.2 at 0.80), 0.85 m is out
# of the legs' reach. The servo targets are clipped at the range (the ctrl range is the joint range), so the joint
# stays inside it and the lifting sole tips toe-down by up to 3.4 deg.
joint_limit_tolerance_deg: 4.0
# Servo gains: the TEO builder's.
servo_kp_scale: 1.0
servo_kv_scale: 1.0
servo_interpolation: hold  # servo targets over a control step: hold (a staircase) or linear (ramped from the last)
torque_scale: 1.0          # on the TEO builder's actuator torque limits
fall_height_fraction: 0.7  # fall: pelvis below this fraction of its start height
fall_tilt_deg: 30.0
fall_on_contact: true
command:                   # env kwargs command_range, command_interval, stand_probability override these
  vx: [-0.06, 0.125]         # m/s, forward up to the default plan's 0.15 m per 1.2 s step
  vy: [-0.03, 0.03]        # m/s, sideways: a step may narrow the stance by v_y x 1.2 s, bounded by the gap between the soles
  yaw_rate: [-0.1, 0.1]    # rad/s: up to 6.9 deg per step (wider ranges fail the construction checks)
  interval: [2.0, 6.0]     # s each command is held
  stand_probability: 0.1   # a zero command (stop in double support) this often
reward_weights:
  tracking_lin_vel: 1.0    # exp(-|v_xy - command_xy|^2 / scale) (Playground's tracking_lin_vel)
  tracking_ang_vel: 0.5    # exp(-(w_z - command_wz)^2 / scale)
  zmp_margin: 1.0
  zmp_outside: -20.0
  capture_margin: 0.5
  control: -0.1
  alive: 1.0
reward_scales:
  tracking_lin_vel: 0.01   # (m/s)^2: 10 cm/s of error scores exp(-1)
  tracking_ang_vel: 0.04   # (rad/s)^2
  zmp_margin: 0.01         # m
  capture_margin: 0.01     # m
push:
  body: pelvis
  impulse: [3.5, 8.5]      # N s
  duration: 0.1
  interval: [2.0, 4.0]
  directions: [0.0, 360.0]
