"""Frozen data sheets of the simulated platforms.

A :class:`RobotSpec` holds every element name a task reads (joints, actuators, sensors,
feet) and the published figures (mass, heights, lengths) that tests check the compiled
MuJoCo model against. Elements are always reached by name through a spec, never by
index literals.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping


@dataclass(frozen=True)
class FootSpec:
    """A rectangular sole.

    Attributes:
        body: name of the MuJoCo body the sole belongs to.
        sole_site: site at the sole centre, on the sole plane, axes aligned with the foot.
        length: sole length along the foot's x axis (m).
        width: sole width along the foot's y axis (m).
        ankle_to_heel: distance from the ankle axis to the heel along x (m).
        ankle_height: ankle axes above the sole plane (m).
        ft_site: site of the 6-axis force/torque sensor between ankle and sole, or ``None``.
        ft_height: height of that sensor above the sole plane (m).
        force_sensor / torque_sensor: names of the MuJoCo force/torque sensors at ``ft_site``.
        contact_sensor: name of the MuJoCo ``contact`` sensor (floor vs. foot, reduce=netforce).
    """

    body: str
    sole_site: str
    length: float
    width: float
    ankle_to_heel: float
    ankle_height: float
    ft_site: str | None = None
    ft_height: float = 0.0
    force_sensor: str | None = None
    torque_sensor: str | None = None
    contact_sensor: str | None = None


@dataclass(frozen=True)
class RobotSpec:
    """Names and published figures of one platform.

    Attributes:
        name: platform name.
        joints: actuated joint names, in the platform's canonical order.
        actuators: actuator names, same order as ``joints``.
        feet: the feet (one or two).
        published: published figures that model tests check (e.g. ``"mass"``, ``"height"``).
        nominal_pose: joint name -> angle (rad) of the nominal stance.
        sources: short citation of where the figures come from.
    """

    name: str
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    feet: tuple[FootSpec, ...]
    published: Mapping[str, float] = field(default_factory=dict)
    nominal_pose: Mapping[str, float] = field(default_factory=dict)
    sources: str = ""
