"""Shared plumbing of the pendulum controllers: observation layout, model parameters, torque scaling."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping, TypeVar

import numpy as np

from biped_envs.config import load_settings
from biped_envs.validation import check_kwargs

from . import dynamics

PLATFORMS = ("AnklePrototype-v0", "DoublePendulum-v0")
T = TypeVar("T")


@dataclass
class PendulumView:
    """What a controller knows about a pendulum env: its platform, parameters and torque limits.

    The observation is read through the task's ``obs_layout`` (blocks ``q, qd, r, rd, rdd``; see
    biped_envs.tasks.pendulum).
    """

    platform: str
    params: Any
    dt: float
    njoints: int
    torque_limits: np.ndarray
    foot: Any = None
    foot_mass: float = 0.0
    layout: dict[str, slice] | None = None

    @classmethod
    def of(cls, env: Any, requires_torque: bool = True, policy: str = "") -> "PendulumView":
        task = env.unwrapped.task
        name = getattr(getattr(task, "platform", None), "name", None)
        if name not in PLATFORMS:
            raise ValueError(f"policy {policy!r} supports the envs {', '.join('biped_envs/' + p for p in PLATFORMS)}; "
                             f"got {name!r}")
        if requires_torque and task.params.actuation != "torque":
            raise ValueError(f"policy {policy!r} needs env kwarg actuation='torque' "
                             f"(got actuation={task.params.actuation!r})")
        foot = task.spec.feet[0]
        foot_mass = float(task.model.body(foot.body).mass[0])
        return cls(name, task.params, task.dt, task.njoints, np.asarray(task.params.torque_limits, float),
                   foot, foot_mass, dict(task.obs_layout))

    def split(self, obs: np.ndarray) -> tuple[np.ndarray, ...]:
        """(q, qd, r, rd, rdd), each (N, J), from a batch of observations."""
        return tuple(obs[:, self.layout[name]] for name in ("q", "qd", "r", "rd", "rdd"))

    def dynamics(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        if self.platform == "AnklePrototype-v0":
            return dynamics.ankle_dynamics(q, qd, p.mass, p.length, p.gravity, p.damping)
        return dynamics.dip_dynamics(q, qd, p.m1, p.l1, p.m2, p.l2, p.gravity, p.friction)

    def normalize(self, torque: np.ndarray) -> np.ndarray:
        return torque / self.torque_limits

    def zmp_torque_bounds(self, margin: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Ankle torques that keep the ZMP inside the free foot's sole (``base="foot"``), else None.

        Quasi-statically the ankle torque tau passes to the ground: the CoP moves by -tau_pitch / W
        along x and +tau_roll / W along y (W = total weight, docs/sources.md#zmp with the foot at rest), so
        tau_pitch in [-toe W, heel W] and |tau_roll| <= (width/2) W, shrunk by ``margin`` (m). On the double
        pendulum only the ankle (pitch) torque is bounded; the hip torque is internal and stays free."""
        if getattr(self.params, "base", "fixed") != "foot":
            return None
        foot = self.foot
        heel = foot.ankle_to_heel - margin
        toe = foot.length - foot.ankle_to_heel - margin
        if self.platform == "AnklePrototype-v0":
            weight = (self.params.mass + self.foot_mass) * self.params.gravity
            side = 0.5 * foot.width - margin
            return np.array([-toe * weight, -side * weight]), np.array([heel * weight, side * weight])
        weight = (self.params.m1 + self.params.m2 + self.foot_mass) * self.params.gravity
        return np.array([-toe * weight, -np.inf]), np.array([heel * weight, np.inf])


def policy_settings(cls: type[T], file: str, overrides: Mapping[str, Any] | None, policy: str,
                    section: str | None = None) -> T:
    """Gains ``cls`` from ``configs/controllers/<file>`` (its ``section``, e.g. the platform) with the policy
    kwargs on top: unknown kwargs raise TypeError naming the allowed ones (as env kwargs do); bad values
    raise :class:`biped_envs.config.ConfigError` naming the file and the key."""
    overrides = dict(overrides or {})
    check_kwargs(f"policy {policy!r}", overrides, {f.name for f in dataclasses.fields(cls)})
    return load_settings(cls, f"controllers/{file}", overrides, section=section)


def check_correction(correction: Any, n: int, names: tuple[str, ...]) -> np.ndarray:
    """A controller's task-space ``correction`` (``act_corrected``) as float64 (n, len(names)); a wrong shape is
    an error naming the expected columns."""
    out = np.asarray(correction, dtype=np.float64)
    if out.shape != (n, len(names)):
        raise ValueError(f"correction has shape {out.shape}; expected ({n}, {len(names)}) = {', '.join(names)}")
    return out
