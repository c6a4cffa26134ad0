"""TEO ankle prototype: a 2-DOF inverted pendulum on TEO's ankle and foot.

Figures: docs/sources.md#ankle-prototype (the thesis's pendulum: point mass m = 10 kg at l = 1 m, friction k = 0.1 as a
joint damping k l^2, g = 9.8) and docs/sources.md#ankle-prototype (EST from TEO's ankle: pitch then roll joints
0.123 m above a 0.245 x 0.14 m sole, ankle 0.070 m from the heel, foot 3.13 kg; torque limits =
TEO's ankle design maxima 59.43 / 49.70 N m, docs/sources.md#teo-actuators; ranges = TEO's soft limits).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources

import mujoco

from ..validation import check_choice, check_positive
from .actuation import ACTUATION_MODES, configure_actuators
from .spec import FootSpec, RobotSpec

BASES = ("fixed", "foot")

ANKLE_SPEC = RobotSpec(
    name="teo_ankle_prototype",
    joints=("ankle_pitch", "ankle_roll"),
    actuators=("ankle_pitch", "ankle_roll"),
    feet=(FootSpec(body="foot", sole_site="sole", length=0.245, width=0.14, ankle_to_heel=0.070,
                   ankle_height=0.123, contact_sensor="foot_contact"),),
    published={"mass": 10.0, "height": 1.0, "foot_mass": 3.13, "ankle_height": 0.123,
               "sole_length": 0.245, "sole_width": 0.14, "ankle_to_heel": 0.070,
               "pitch_torque_limit": 59.43, "roll_torque_limit": 49.70},
    nominal_pose={"ankle_pitch": 0.0, "ankle_roll": 0.0},
    sources="docs/sources.md#ankle-prototype (EST from TEO's ankle: #teo-leg-joints to #teo-foot)",
)


@dataclass(frozen=True)
class AnkleParams:
    """Physical parameters of the ankle prototype (env kwargs of the same names)."""

    mass: float = 10.0          # pendulum point mass (kg), docs/sources.md#ankle-prototype
    length: float = 1.0         # ankle axes to the point mass (m), docs/sources.md#ankle-prototype
    friction: float = 0.1       # k of the thesis: tip friction force k l thetadot -> damping k l^2
    gravity: float = 9.8        # m/s^2, docs/sources.md#ankle-prototype
    base: str = "fixed"         # "fixed": clamped test bench; "foot": the foot stands on the floor
    actuation: str = "torque"   # "torque" motors or "position" servos
    pitch_torque_limit: float = 59.43
    roll_torque_limit: float = 49.70
    servo_kp: float = 600.0     # N m/rad (EST) for actuation="position"
    servo_kv: float = 40.0      # N m s/rad (EST)

    def __post_init__(self) -> None:
        for name in ("mass", "length", "gravity", "pitch_torque_limit", "roll_torque_limit",
                     "servo_kp", "servo_kv"):
            check_positive(name, getattr(self, name))
        from ..validation import check_real
        check_real("friction", self.friction, low=0.0)
        check_choice("base", self.base, BASES)
        check_choice("actuation", self.actuation, ACTUATION_MODES)

    @property
    def damping(self) -> float:
        """Joint damping k l^2 (N m s/rad): the friction force k l thetadot at the tip,
        docs/sources.md#ankle-prototype."""
        return self.friction * self.length ** 2

    @property
    def torque_limits(self) -> tuple[float, float]:
        return (self.pitch_torque_limit, self.roll_torque_limit)


def _asset(name: str) -> str:
    return resources.files("biped_envs.assets").joinpath(name).read_text()


@functools.lru_cache(maxsize=32)
def build_ankle_model(params: AnkleParams) -> mujoco.MjModel:
    """Compile the ankle prototype for ``params`` (cached: MjModel is shared read-only)."""
    spec = mujoco.MjSpec.from_string(_asset("ankle_prototype.xml"))
    spec.option.gravity = [0.0, 0.0, -params.gravity]
    pendulum = spec.body("pendulum")
    pendulum.mass = params.mass
    pendulum.ipos = [0.0, 0.0, params.length]
    spec.geom("rod").fromto = [0, 0, 0, 0, 0, params.length]
    spec.geom("bob").pos = [0, 0, params.length]
    spec.site("tip").pos = [0, 0, params.length]
    for joint in ANKLE_SPEC.joints:
        spec.joint(joint).damping = [params.damping, 0.0, 0.0]
    if params.base == "foot":
        spec.body("foot").add_freejoint(name="foot_free")
    configure_actuators(spec, ANKLE_SPEC.joints, params.actuation, params.torque_limits,
                        (params.servo_kp,) * 2, (params.servo_kv,) * 2)
    return spec.compile()


def ankle_range_deg() -> dict[str, tuple[float, float]]:
    """Joint ranges of the compiled default model in degrees (TEO's ankle soft limits)."""
    m = build_ankle_model(AnkleParams())
    return {j: tuple(math.degrees(v) for v in m.joint(j).range) for j in ANKLE_SPEC.joints}
