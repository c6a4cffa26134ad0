# Model matching / computed torque (docs/sources.md#model-matching). variant "thesis": v = r' + a (r - y), a = 0.8 (thesis eq. 2.11);
# variant "corrected" (default): v = r'' + kd (r' - y') + kp (r - y) through the full model M(q) v + h(q, q').
AnklePrototype-v0:
  variant: corrected
  a: 0.8
  kp: 36.0      # 1/s^2  (closed-loop natural frequency 6 rad/s, critically damped)
  kd: 12.0      # 1/s
  zmp_margin: 0.01   # m: base="foot" clips ankle torques so the quasi-static ZMP stays this far inside the sole
DoublePendulum-v0:
  variant: corrected
  a: 0.8
  kp: 100.0
  kd: 20.0
  zmp_margin: 0.01
