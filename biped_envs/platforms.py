"""The registered platforms: which robot, which task family, which config."""

from __future__ import annotations

from typing import Any

import numpy as np

from .robots.ankle import ANKLE_SPEC, AnkleParams, build_ankle_model
from .robots.dip import DIP_SPEC, JOINT_TO_ABSOLUTE, DIPParams, build_dip_model
from .tasks.base import Task
from .tasks.pendulum import Platform, PendulumTask

ANKLE = Platform(
    name="AnklePrototype-v0", spec=ANKLE_SPEC, params_cls=AnkleParams, build=build_ankle_model,
    config="envs/ankle_prototype.yaml", to_absolute=np.eye(2),
    references=("thesis_steps", "min_jerk", "random"), default_reference="thesis_steps",
)
DIP = Platform(
    name="DoublePendulum-v0", spec=DIP_SPEC, params_cls=DIPParams, build=build_dip_model,
    config="envs/double_pendulum.yaml", to_absolute=JOINT_TO_ABSOLUTE,
    references=("thesis_smooth", "thesis_steps", "min_jerk", "random"), default_reference="thesis_smooth",
    sagittal=True,
)


def make_ankle_task(**kwargs: Any) -> Task:
    return PendulumTask(ANKLE, **kwargs)


def make_dip_task(**kwargs: Any) -> Task:
    return PendulumTask(DIP, **kwargs)


def make_teo_balance_task(**kwargs: Any) -> Task:
    from .tasks.teo_balance import TEOBalanceTask
    return TEOBalanceTask(**kwargs)


def make_teo_squat_task(**kwargs: Any) -> Task:
    from .tasks.teo_squat import TEOSquatTask
    return TEOSquatTask(**kwargs)


def make_hoap3_walk_task(**kwargs: Any) -> Task:
    from .tasks.walk import WalkTask, hoap3_robot
    return WalkTask(hoap3_robot(), **kwargs)


def make_teo_walk_task(**kwargs: Any) -> Task:
    from .tasks.walk import WalkTask, teo_robot
    return WalkTask(teo_robot(), **kwargs)


def make_hoap3_joystick_task(**kwargs: Any) -> Task:
    from .tasks.joystick import JoystickTask, joystick_robot
    from .tasks.walk import hoap3_robot
    return JoystickTask(joystick_robot(hoap3_robot(), "biped_envs/HOAP3Joystick-v0"), **kwargs)


def make_teo_joystick_task(**kwargs: Any) -> Task:
    from .tasks.joystick import JoystickTask, joystick_robot
    from .tasks.walk import teo_robot
    return JoystickTask(joystick_robot(teo_robot(), "biped_envs/TEOJoystick-v0"), **kwargs)
