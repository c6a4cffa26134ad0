# LQR on the linearized model (docs/sources.md#double-pendulum for the double pendulum; one SIP per plane for the ankle):
# u = u_ff(r) - K (x - x_r), K from the continuous algebraic Riccati equation (scipy).
# q: state weights per [angle, rate] of each link; r: input weight per joint.
AnklePrototype-v0:
  q: [400.0, 10.0]
  r: 0.001
DoublePendulum-v0:
  q: [1000.0, 10.0, 1000.0, 10.0]
  r: 0.0001
