# PID per joint on the angle error e = r - q (the thesis's baseline): tau = kp e + ki int(e) + kd e'.
# Gains per joint (N m/rad, N m/(rad s), N m s/rad); EST, tuned for the default parameters.
AnklePrototype-v0:
  kp: [250.0, 250.0]
  ki: [150.0, 150.0]
  kd: [45.0, 45.0]
DoublePendulum-v0:
  kp: [2500.0, 600.0]
  ki: [500.0, 100.0]
  kd: [600.0, 60.0]
