"""The lower body as a sagittal double inverted pendulum (thesis ch. 2.4 and 5, docs/sources.md#double-pendulum).

Point masses m1 at l1 (ankle to hip) and m2 at l2 above the hip; joint damping k (docs/sources.md#double-pendulum:
"a damping of 0.1 N m s at each joint"); TEO's foot (docs/sources.md#teo-foot: sole 0.245 x 0.14 m, ankle axis
0.070 m from the heel and 0.123 m above the sole, 3.13 kg, the same foot as the ankle prototype's) clamped on a
force plate (``base="fixed"``) or standing free on the floor (``base="foot"``): then the foot tips about a sole
edge once the ZMP reaches it, i.e. once the ankle torque exceeds what the sole can react, about m g d for the
distance d from the ankle's ground projection to that edge.
The hip joint is relative: theta2 (absolute, docs/sources.md#double-pendulum) = ankle + hip. Torque limits are EST
(not published): 800 N m at the ankle, 300 N m at the hip, enough for the thesis's ranges.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from ..validation import check_choice, check_positive, check_real
from .actuation import ACTUATION_MODES, configure_actuators
from .ankle import BASES, _asset
from .spec import FootSpec, RobotSpec

DIP_SPEC = RobotSpec(
    name="double_inverted_pendulum",
    joints=("ankle", "hip"),
    actuators=("ankle", "hip"),
    feet=(FootSpec(body="foot", sole_site="sole", length=0.245, width=0.14, ankle_to_heel=0.070,
                   ankle_height=0.123, contact_sensor="foot_contact"),),
    published={"m1": 50.0, "l1": 1.0, "m2": 20.0, "l2": 0.2, "friction": 0.1, "gravity": 9.8,
               "eig_fast": 8.55, "eig_slow": 3.03},
    nominal_pose={"ankle": 0.0, "hip": 0.0},
    sources="thesis eq. 2.18 (docs/sources.md#double-pendulum); docs/sources.md#teo-foot (foot)",
)


@dataclass(frozen=True)
class DIPParams:
    """Physical parameters of the double pendulum (env kwargs of the same names)."""

    m1: float = 50.0
    l1: float = 1.0
    m2: float = 20.0
    l2: float = 0.2
    friction: float = 0.1
    gravity: float = 9.8
    base: str = "fixed"         # "fixed": foot clamped on a force plate; "foot": the foot stands on the floor
    actuation: str = "torque"
    ankle_torque_limit: float = 800.0
    hip_torque_limit: float = 300.0
    servo_kp: float = 3000.0   # EST, actuation="position"
    servo_kv: float = 300.0

    def __post_init__(self) -> None:
        for name in ("m1", "l1", "m2", "l2", "gravity", "ankle_torque_limit", "hip_torque_limit",
                     "servo_kp", "servo_kv"):
            check_positive(name, getattr(self, name))
        check_real("friction", self.friction, low=0.0)
        check_choice("base", self.base, BASES)
        check_choice("actuation", self.actuation, ACTUATION_MODES)

    @property
    def torque_limits(self) -> tuple[float, float]:
        return (self.ankle_torque_limit, self.hip_torque_limit)


def linear_model(p: DIPParams) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of thesis eq. 2.18 (docs/sources.md#double-pendulum), x = [th1, th1dot, th2, th2dot] absolute angles,
    u = generalized forces on (th1, th2). Physical joint torques map as u = [tau_a - tau_h, tau_h]."""
    m1, l1, m2, l2, g = p.m1, p.l1, p.m2, p.l2, p.gravity
    a = np.array([
        [0, 1, 0, 0],
        [g * (m1 + m2) / (m1 * l1), 0, -m2 * g / (m1 * l1), 0],
        [0, 0, 0, 1],
        [-g * (m1 + m2) / (m1 * l2), 0, g * (m1 + m2) / (m1 * l2), 0],
    ], dtype=float)
    b = np.array([
        [0, 0],
        [1 / (m1 * l1 ** 2), -1 / (m1 * l1 * l2)],
        [0, 0],
        [-1 / (m1 * l1 * l2), (m1 + m2) / (m1 * m2 * l2 ** 2)],
    ], dtype=float)
    return a, b


# relative joint angles q = [ankle, hip] -> absolute theta = T q; generalized forces u = T^-T tau
JOINT_TO_ABSOLUTE = np.array([[1.0, 0.0], [1.0, 1.0]])
TORQUE_TO_GENERALIZED = np.array([[1.0, -1.0], [0.0, 1.0]])


@functools.lru_cache(maxsize=32)
def build_dip_model(params: DIPParams) -> mujoco.MjModel:
    """Compile the double pendulum for ``params`` (cached)."""
    spec = mujoco.MjSpec.from_string(_asset("double_pendulum.xml"))
    spec.option.gravity = [0.0, 0.0, -params.gravity]
    link1, link2 = spec.body("link1"), spec.body("link2")
    link1.mass, link1.ipos = params.m1, [0, 0, params.l1]
    link2.mass, link2.ipos, link2.pos = params.m2, [0, 0, params.l2], [0, 0, params.l1]
    spec.geom("shank").fromto = [0, 0, 0, 0, 0, params.l1]
    spec.geom("hip_mass").pos = [0, 0, params.l1]
    spec.geom("trunk").fromto = [0, 0, 0, 0, 0, params.l2]
    spec.geom("trunk_mass").pos = [0, 0, params.l2]
    for joint in DIP_SPEC.joints:
        spec.joint(joint).damping = [params.friction, 0.0, 0.0]
    if params.base == "foot":
        spec.body("foot").add_freejoint(name="foot_free")
    configure_actuators(spec, DIP_SPEC.joints, params.actuation, params.torque_limits,
                        (params.servo_kp,) * 2, (params.servo_kv,) * 2)
    return spec.compile()
