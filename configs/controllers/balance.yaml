# BalancePolicy (agents/controllers/balance.py) for biped_envs/TEOBalance-v0 (and TEOSquat-v0):
# posture servo targets (the nominal pose) + capture-point / DCM feedback through the ankles (docs/sources.md#capture-point),
#   xi = c + cdot / omega,  omega = sqrt(g / z_c)          (capture point, Pratt et al. 2006)
#   p_d = xi + k_xi (xi - xi_ref), clipped to the support rectangle shrunk by support_margin
#                                                         (DCM / ZMP feedback, Englsberger et al. 2011; Kajita 2014)
#   ankle pitch offset  = +ankle_gain m g (p_d - c)_x / (n_feet kp_pitch)   (toes down moves the CoP forward)
#   ankle roll offset   = -ankle_gain m g (p_d - c)_y / (n_feet kp_roll)
# optional hip strategy: hip pitch/roll offsets hip_gain * (p_d unclipped - p_d clipped), and a trunk-upright
# term on the hips from the IMU. Every key can be overridden with --policy-kwargs key=value; unknown keys fail.
# EST: tuned by hand on the default model against seeded pushes (see README "push recovery").
k_xi: 1.0               # DCM feedback gain (dimensionless): p_d - xi_ref = (1 + k_xi) (xi - xi_ref)
support_margin: 0.02    # m, the desired CoP stays this far inside the support rectangle
ankle_gain: 1.0         # scale on the quasi-static torque -> servo-offset conversion m g dp / kp
ankle_max_deg: 8.0      # clip of each ankle offset
hip_gain: 0.0           # rad per m of desired-CoP excess beyond the support rectangle (0: ankle strategy only)
hip_max_deg: 15.0       # clip of each hip offset
trunk_kp: 0.0           # rad of hip pitch/roll per rad of pelvis tilt (upright posture term; 0: off)
trunk_kd: 0.0           # rad of hip pitch/roll per rad/s of IMU rate
