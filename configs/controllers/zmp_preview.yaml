# policy zmp-preview (agents/controllers/zmp_preview.py); policy kwargs override these.
HOAP3Walk-v0:
  com_iterations: 1        # fixed-point iterations of the pelvis on the model's whole-body CoM
  second_stage: false      # preview control on the measured ZMP error (FIFO delay of one preview time)
  second_stage_gain: 0.3  # on the stage-2 CoM correction (1.0 and 0.5 make the 12-step walk fall)
  deflection_compensation: 0.0
  velocity_feedforward: 0.0
TEOWalk-v0:
  com_iterations: 2
  second_stage: false
  second_stage_gain: 0.3
  deflection_compensation: 1.0
  velocity_feedforward: 1.0
