# Knee-bend tracking for TEO (policy `squat`, agents/controllers/squat.py); EST, tuned on the default model.
TEOSquat-v0:
  table_points: 61           # heights in the feed-forward pose table (CoM IK over the bend's range)
  com_ki: [2.0, 2.0, 2.0]    # 1/s, integral of the measured CoM error (x, y, z) moving the pelvis target
  com_windup: [0.03, 0.03, 0.02]   # m, clamp of that pelvis correction... of the integral (m s)
  joint_ki: 5.0              # 1/s, integral of (IK target - measured angle) added to each servo target
  joint_windup_deg: 5.0      # deg, clamp of that servo-target correction
  velocity_feedforward: 1.0  # 1 = add the servo lag (kv/kp) dq*/dt of the reference motion
  ankle_kp: 0.0              # rad/m, capture-point feedback through the ankles (off)
