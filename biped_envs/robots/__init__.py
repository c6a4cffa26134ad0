"""Platforms: frozen RobotSpecs and model builders (MjSpec edits of the MJCF assets).

The humanoids (:mod:`.hoap3`, :mod:`.teo`) name a joint of a side chain ``<side>_<kind>``: :data:`SIDES`, right
first, and the leg chain's kinds :data:`LEG_JOINT_KINDS` from the hip down (the order of the analytic leg IK,
:mod:`.leg_ik`).
"""

from __future__ import annotations

from typing import Sequence

SIDES: tuple[str, ...] = ("right", "left")
#: a leg's joints from the hip down (the humanoids' and the leg IK's order)
LEG_JOINT_KINDS: tuple[str, ...] = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")


def sided(kinds: Sequence[str]) -> tuple[str, ...]:
    """The joints ``<side>_<kind>`` of both sides, right side first, each in the order of ``kinds``."""
    return tuple(f"{side}_{kind}" for side in SIDES for kind in kinds)


#: both legs' joints, the right leg first
LEG_JOINTS: tuple[str, ...] = sided(LEG_JOINT_KINDS)


def joint_kind(joint: str) -> str:
    """The kind of a sided joint (``right_knee`` -> ``knee``); any other joint name unchanged."""
    for side in SIDES:
        if joint.startswith(side + "_"):
            return joint[len(side) + 1:]
    return joint
