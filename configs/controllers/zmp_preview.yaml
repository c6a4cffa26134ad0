# policy zmp-preview (agents/controllers/zmp_preview.py); policy kwargs override these.
HOAP3Walk-v0:
  com_iterations: 1        # fixed-point iterations of the pelvis on the model's whole-body CoM
  second_stage: false      # preview control on the measured ZMP error (FIFO delay of one preview time)
  second_stage_gain: 0.3  # on the stage-2 CoM correction (1.0 and 0.5 make the 12-step walk fall)
  deflection_compensation: 0.0   # HOAP-3 (8.8 kg) walks on its stiff servos without the feed-forward terms
  velocity_feedforward: 0.0
  dcm_gain: 0.0
  dcm_max_shift: 0.0
TEOWalk-v0:
  com_iterations: 2
  second_stage: false
  second_stage_gain: 0.3
  deflection_compensation: 1.0   # targets + inverse-dynamics torque / kp (without: falls at the 2nd-3rd step)
  velocity_feedforward: 1.0      # + (kv / kp) target rate (the servos' 40-80 ms lag)
  dcm_gain: 4.0                  # ZMP shift = 4 x capture-point error (the sway's error decays at 3 omega)
  dcm_max_shift: 0.05            # m, clip of that shift
