# policy zmp-preview (agents/controllers/zmp_preview.py); policy kwargs override these.
HOAP3Walk-v0: &hoap3
  com_iterations: 1        # fixed-point iterations of the pelvis on the model's whole-body CoM
  second_stage: false      # preview control on the measured ZMP error (FIFO delay of one preview time)
  second_stage_gain: 0.3  # on the stage-2 CoM correction (1.0 and 0.5 make the 12-step walk fall)
  deflection_compensation: 1.0   # targets + inverse-dynamics torque / kp: falls 0.25 -> 0.15-0.20 at 1 N s pushes
  velocity_feedforward: 0.0
  dcm_gain: 6.0            # ZMP shift = 6 x capture-point error through the ankles (0 before step adjustment)
  dcm_max_shift: 0.04      # m, clip of that shift (the sole reaches 54 mm to the heel and toe)
  swing_tilt_compensation: 1.0   # swing leg solved for the IMU's tilt (a rolled body lands the foot early)
  # DCM step adjustment (biped_envs/gait/step_adjustment.py); landing limits between ZMP rest points (the plan's
  # footsteps), in the stance foot's frame. The walk of the thesis (no push recovery) bit for bit:
  # step_adjustment=false swing_tilt_compensation=0 dcm_gain=0 dcm_max_shift=0 deflection_compensation=0
  step_adjustment: true
  step_gain: 0.5           # fraction of the predicted touch-down DCM error placed per tick
  step_max_growth: 3.0     # cap on exp(omega t_rem)
  step_deadband: 0.012     # m of DCM error left to the servos (an unpushed walk's error reaches 12 mm)
  step_freeze: 0.25        # last fraction of the swing with the landing point fixed
  step_max_forward: 0.12   # m
  step_max_backward: 0.06  # m
  step_min_width: 0.078    # m: sole width 0.073 + 5 mm, the legs never cross
  step_max_width: 0.14     # m
TEOWalk-v0: &teo
  com_iterations: 2
  second_stage: false
  second_stage_gain: 0.3
  deflection_compensation: 1.0   # targets + inverse-dynamics torque / kp (without: falls at the 2nd-3rd step)
  velocity_feedforward: 1.0      # + (kv / kp) target rate (the servos' 40-80 ms lag)
  dcm_gain: 4.0                  # ZMP shift = 4 x capture-point error (the sway's error decays at 3 omega)
  dcm_max_shift: 0.05            # m, clip of that shift
  # the walk before step adjustment, bit for bit: step_adjustment=false
  swing_tilt_compensation: 0.0   # with TEO's deflection compensation it tips the robot (falls 1.0 at 11 N s)
  step_adjustment: true
  step_gain: 0.5
  step_max_growth: 3.0
  step_deadband: 0.03     # m: an unpushed walk's DCM error reaches 29 mm (at 0.01 the walk drifts 13 cm long)
  step_freeze: 0.25
  step_max_forward: 0.20
  step_max_backward: 0.10
  step_min_width: 0.07     # m between rest points (inset 0.04 each): sole centres 0.15 apart, sole width 0.14
  step_max_width: 0.30
# The joystick envs: the walking sections; step adjustment needs a fixed plan (not yet the online one)
HOAP3Joystick-v0:
  <<: *hoap3
  step_adjustment: false
TEOJoystick-v0:
  <<: *teo
  step_adjustment: false
# The walks before push recovery (the source documents' controller), bit for bit: these kwargs on top of a
# section (agents/controllers/zmp_preview.py without_push_recovery; the reproduce experiments use them).
without_push_recovery:
  HOAP3Walk-v0: {step_adjustment: false, swing_tilt_compensation: 0.0, dcm_gain: 0.0, dcm_max_shift: 0.0,
                 deflection_compensation: 0.0}
  TEOWalk-v0: {step_adjustment: false}
