# Knee-bend tracking for TEO (policy `squat`, agents/controllers/squat.py); EST, tuned on the default model.
TEOSquat-v0:
  table_points: 61           # heights in the feed-forward pose table (CoM IK over the bend's range)
  com_ki: [1.0, 1.0, 2.0]    # 1/s, integral of the measured CoM error (x, y, z) moving the pelvis target
  com_max: [0.03, 0.03, 0.02]   # m, largest pelvis correction of that integral (anti-windup)
  joint_ki: 0.5              # 1/s, integral of (IK target - measured angle) added to each servo target
  joint_max_deg: 3.0         # deg, largest servo-target correction of that integral
  velocity_feedforward: 1.0  # 1 = add the servo lag (kv/kp) dq*/dt of the reference motion; 0 = off
  ankle_kp: 1.5              # rad/m, capture-point feedback through the ankle pitch/roll (0 = off)
