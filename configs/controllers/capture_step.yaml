# CaptureStepPolicy (agents/controllers/capture_step.py) for biped_envs/TEOBalance-v0: the balance law while the
# capture point xi = c + cdot / omega stays in the safe region, capture-point steps when it leaves it
# (Pratt et al. 2006; Koolen et al. 2012; Englsberger et al. 2015):
#   xi_td  = p + (xi - p) exp(omega * remaining swing time)      (p: the stance CoP, the sole point nearest xi)
#   target = xi_td + capture_offset along the step, no crossing, inside the legs' commandable reach
# then the balance law on the landed stance (its posture by the leg IK), more steps while xi leaves it, and
# optionally a closing step back to the nominal stance. Every key can be overridden with --policy-kwargs
# key=value; unknown keys fail. EST: tuned by hand on seeded pushes (push sweep, random 10-30 N s pushes).
# --- when to step
safe_margin: 0.02       # m, a step starts when xi comes this close to the edge of the stance's support rectangle
lateral_margin: 0.02    # m, the same across (negative: xi beyond the edge), where a side step helps less (see docs)
double_min: 0.04        # s, least double support before another recovery step
# --- the swing
step_time: 0.4          # s, planned swing duration (TEO's 39 N m hip pitch limits faster swings)
step_height: 0.025      # m, peak sole height (TEO's knee reaches 48.6 deg within the action's +-0.5 rad)
capture_offset: 0.05    # m, the swing sole lands this far beyond the predicted touch-down capture point
side_offset: 0.0        # m, the same for a side step (xi leaving beyond a sole's centre line sideways)
min_width: 0.18         # m, least lateral distance of the sole centres (soles 0.14 m wide: no crossing)
freeze_phase: 0.75      # swing phase after which the step target is no longer re-planned
touchdown_phase: 0.8    # swing phase from which a loaded swing foot ends the swing (an early touch-down)
touchdown_force: 0.1    # fraction of m g on the swing foot that counts as a touch-down
touchdown_timeout: 0.15 # s after the planned touch-down at which the swing ends regardless
# --- joint targets while stepping
cop_margin: 0.01        # m, the desired CoPs stay this far inside each sole
upright_gain: 1.0       # support legs' IK for the pelvis tilt scaled by 1 - upright_gain (1: upright pelvis)
ankle_slack_deg: 8.0    # deg the ankle pitch may be planned past its range (the sole lands tilted, flattens)
feedforward_gain: 1.5   # scale on the stance leg's static torques J^T w (the servo target offset tau / kp)
ankle_max_deg: 10.0     # clip of each feed-forward target offset
velocity_lead: 1.0      # scale on the swing leg's servo-lag lead (kv / kp) dq_target/dt
pelvis_drop: 0.0        # m, preferred pelvis height below nominal (lower where the legs need it)
# --- after the touch-down
rest_time: 0.3          # s, time constant of the stepped posture's pelvis moving over the soles' midpoint
close_tol: 0.03         # m, a stepped stance this close to the nominal one goes back to the nominal posture
close_step: false       # take a closing step back to the nominal stance once settled
settle_tol: 0.03        # m, settled: xi this close to balance's reference ...
settle_speed: 0.1       # m/s ... the CoM slower than this ...
settle_time: 1.0        # s ... and this long in double support
shift_time: 0.4         # s, time constant of the CoM reference moving over the staying foot (closing step)
shift_tol: 0.03         # m, xi and the reference this close to the staying sole's centre start the closing swing
min_load: 0.0           # least share of the weight each foot's feed-forward carries in double support
k_xi: 1.0               # DCM feedback gain of the weight shift and of the closing step's stance foot
balance: {}             # overrides of configs/controllers/balance.yaml for the balance law (e.g. {hip_gain: 3.0})
balance_frontal: {k_xi: 2.0, hip_gain: 3.0}  # ... and on top of them for its roll joints (the frontal plane)
