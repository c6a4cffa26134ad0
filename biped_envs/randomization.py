"""Domain randomization: per-episode model variants, sensor noise, action delay and push schedules.

The env kwarg ``randomization`` is ``"none"`` (the default: nothing is drawn, every trajectory is
bit-identical to an env built without the kwarg), ``"mild"``, ``"strong"`` (the presets
``configs/randomization/<name>.yaml``) or a path to a YAML file of ranges. Every key is optional;
a key left out is not randomized. Ranges are ``[low, high]`` pairs drawn uniformly, once per
episode, at the row's reset (like MuJoCo Playground's ``domain_randomize`` and humanoid-gym's
``domain_rand``, see ``docs/sources.md#domain-randomization``):

=====================  ===========  ===========================================================================
key                    shape drawn  effect on the row's own copy of the nominal MjModel ``m0``
=====================  ===========  ===========================================================================
``friction``           1            sliding friction of every geom ``geom_friction[:, 0] = f`` (contacts use
                                    the larger of the two geoms' coefficients, so every contact gets ``f``)
``mass_scale``         nbody - 1    ``body_mass[b] = s_b m0.body_mass[b]`` and ``body_inertia[b]`` scaled alike
                                    (the body keeps its shape: same radii of gyration)
``base_mass``          1            kg added to the base body's mass (inertia scaled by the mass ratio)
``com_offset``         3            m added to the base body's CoM position ``body_ipos``
``damping_scale``      nv           ``dof_damping = s m0.dof_damping``
``armature_scale``     nv           ``dof_armature = s m0.dof_armature``
``actuator_strength``  nu           the actuator force map scaled: ``gainprm[:, 0]``, ``biasprm[:, 0:3]`` and
                                    ``actuator_forcerange`` times ``k``, so that the force of every control
                                    and state is ``k`` times nominal, saturation included
``action_delay``       1 (int)      the ctrl of step t is computed from the action of step t - d (control
                                    steps, integer uniform in [low, high]; the nominal action before the start)
``push``               schedule     pushes at times ``t_1 = u_1``, ``t_k = t_{k-1} + u_k`` (``u`` uniform in
                                    ``interval``, s) up to the episode's end, each a horizontal velocity
                                    change ``v`` (uniform in ``velocity``, m/s) in a uniform direction, i.e.
                                    an impulse ``J = M v`` with M the robot's total mass
=====================  ===========  ===========================================================================

``sensor_noise`` (``{block: half_width}``) adds uniform noise ``U(-w, w)`` to the observation blocks
(``task.obs_layout``) ``q``, ``qd``, ``gyro``, ``gravity``, ``com``, ``com_vel``, ``pelvis_height``,
``foot_force`` at every step and reset (the policy's input only: rewards and terminations read the clean
sensors); blocks a task does not have are skipped. ``base_body`` names the base body (default: the
heaviest body, e.g. TEO's torso, the pendulums' link: the randomizers' "torso"). After the edits ``mj_setConst``
recomputes the model's derived constants
(subtree masses, ``dof_invweight0`` of the constraint regularization, ...).

Seeding: each row draws from its own generator ``state.rng[row]`` (seeded by ``reset(seed=...)`` from
the env's seed, as every other reset draw), in the key order of the table, before the task's own reset
draws; sensor noise draws after each step from the same generator, only for active rows. So the
single env seeded with ``s + i`` and row i of a vector env seeded with ``s`` stay bit-identical.
The drawn values are in the reset info as ``randomization/<key>`` (``push`` as ``push_count`` and
``push_impulse_max``, N s).

Vector env: every row steps its own MjModel. ``mujoco.batch.Batch.set_models`` runs simulation i on
``models[i]`` (models of one size signature, such as copies of one model with other parameters; the
same contract as ``mujoco.rollout.rollout``'s list of models), see :mod:`biped_envs.sim`.
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import mujoco
import numpy as np

from .config import ConfigError, load_yaml

#: the preset names (``configs/randomization/<name>.yaml``) besides ``"none"``
PRESETS = ("mild", "strong")
#: ranges of one value per episode: key -> (lower bound of low, strict, unit)
SCALAR_RANGES = {
    "friction": (0.0, True, "sliding friction coefficient"),
    "mass_scale": (0.0, True, "factor"),
    "base_mass": (None, False, "kg"),
    "com_offset": (None, False, "m"),
    "damping_scale": (0.0, False, "factor"),
    "armature_scale": (0.0, False, "factor"),
    "actuator_strength": (0.0, False, "factor"),
    "action_delay": (0.0, False, "control steps"),
}
#: observation blocks ``sensor_noise`` may name (blocks of the tasks' ``obs_layout`` read from sensors)
NOISE_BLOCKS = ("q", "qd", "gyro", "gravity", "com", "com_vel", "pelvis_height", "foot_force")
KEYS = tuple(SCALAR_RANGES) + ("sensor_noise", "push", "base_body")
#: the most control steps ``action_delay`` may ask for
MAX_ACTION_DELAY = 50


@dataclass(frozen=True)
class PushRanges:
    """Randomized push schedule: ``interval`` (s) between pushes, ``velocity`` (m/s) change per push."""

    interval: tuple[float, float]
    velocity: tuple[float, float]


@dataclass(frozen=True)
class RandomizationSpec:
    """Validated ranges of one randomization config (module docstring); ``source`` names it in messages."""

    source: str
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    sensor_noise: dict[str, float] = field(default_factory=dict)
    push: PushRanges | None = None
    base_body: str | None = None


def _pair(where: str, key: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise ConfigError(f"{where}: {key}={value!r} must be a [low, high] pair of numbers")
    low, high = float(value[0]), float(value[1])
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ConfigError(f"{where}: {key}={list(value)!r} must be finite")
    if low > high:
        raise ConfigError(f"{where}: {key}={list(value)!r} must have low <= high")
    return low, high


def parse_spec(data: Mapping[str, Any], where: str) -> RandomizationSpec:
    """Validate a mapping of ranges (module docstring); raise ``ConfigError`` naming the key and the rule."""
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown randomization key(s) {', '.join(unknown)}; allowed: {', '.join(KEYS)}")
    ranges: dict[str, tuple[float, float]] = {}
    for key, (bound, strict, unit) in SCALAR_RANGES.items():
        if key not in data:
            continue
        low, high = _pair(where, key, data[key])
        if bound is not None and (low <= bound if strict else low < bound):
            raise ConfigError(f"{where}: {key}={[low, high]!r} ({unit}) "
                              f"must have low {'>' if strict else '>='} {bound}")
        if key == "action_delay":
            if low != int(low) or high != int(high) or high > MAX_ACTION_DELAY:
                raise ConfigError(f"{where}: action_delay={[low, high]!r} must be whole control steps in "
                                  f"[0, {MAX_ACTION_DELAY}]")
        ranges[key] = (low, high)
    noise: dict[str, float] = {}
    raw_noise = data.get("sensor_noise", {}) or {}
    if not isinstance(raw_noise, Mapping):
        raise ConfigError(f"{where}: sensor_noise must be a mapping of observation block -> half width")
    for block, width in raw_noise.items():
        if block not in NOISE_BLOCKS:
            raise ConfigError(f"{where}: sensor_noise block {block!r} is not known; allowed: {', '.join(NOISE_BLOCKS)}")
        if isinstance(width, bool) or not isinstance(width, (int, float)) or not math.isfinite(width) or width < 0:
            raise ConfigError(f"{where}: sensor_noise.{block}={width!r} must be a finite number >= 0")
        noise[str(block)] = float(width)
    push = None
    if data.get("push") is not None:
        raw = data["push"]
        if not isinstance(raw, Mapping) or set(raw) != {"interval", "velocity"}:
            raise ConfigError(f"{where}: push={raw!r} must be a mapping with exactly the keys interval, velocity")
        interval = _pair(where, "push.interval", raw["interval"])
        velocity = _pair(where, "push.velocity", raw["velocity"])
        if interval[0] <= 0:
            raise ConfigError(f"{where}: push.interval={list(interval)!r} (s) must have low > 0")
        if velocity[0] < 0:
            raise ConfigError(f"{where}: push.velocity={list(velocity)!r} (m/s) must have low >= 0")
        push = PushRanges(interval, velocity)
    base_body = data.get("base_body")
    if base_body is not None and not isinstance(base_body, str):
        raise ConfigError(f"{where}: base_body={base_body!r} must be a body name")
    return RandomizationSpec(where, ranges, noise, push, base_body)


def load_randomization(value: Any) -> RandomizationSpec | None:
    """The ``randomization`` kwarg: ``"none"`` -> None; ``"mild"`` / ``"strong"`` -> the preset; a path to
    a YAML file of ranges; an already parsed :class:`RandomizationSpec` passes through."""
    if isinstance(value, RandomizationSpec):
        return value
    if value is None or value == "none":
        return None
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"randomization={value!r} must be 'none', {', '.join(map(repr, PRESETS))} or a YAML path")
    name = f"randomization/{value}.yaml" if value in PRESETS else value
    if value not in PRESETS and not Path(value).is_file():
        raise ValueError(f"randomization={value!r} is not allowed; choose 'none', "
                         f"{', '.join(map(repr, PRESETS))} or the path of a YAML file of ranges")
    return parse_spec(load_yaml(name), str(name))


def task_kwargs_for(spec: RandomizationSpec | None, kwargs: dict[str, Any]) -> dict[str, Any]:
    """The task kwargs an env with ``spec`` builds its task with: with randomized pushes and no pushes of the
    caller's (``pushes`` / ``push_schedule``), an empty ``push_schedule`` that the randomizer fills per episode."""
    if spec is None or spec.push is None or "pushes" in kwargs or "push_schedule" in kwargs:
        return kwargs
    return dict(kwargs, push_schedule=[])


class Randomizer:
    """Per-row draws of one :class:`RandomizationSpec` for a task over ``num_rows`` rows."""

    def __init__(self, spec: RandomizationSpec, task: Any, num_rows: int):
        self.spec = spec
        self.task = task
        model: mujoco.MjModel = task.model
        self.nominal = model
        self.n = int(num_rows)
        self.ranges = dict(spec.ranges)
        body_name = spec.base_body
        if body_name is None:   # the heaviest body: the randomizers' "torso", the robot's main mass
            body_name = model.body(int(np.argmax(model.body_mass))).name
        try:
            self.base_body = model.body(body_name).id
        except KeyError as exc:
            names = [model.body(i).name for i in range(1, model.nbody)]
            raise ValueError(f"{spec.source}: base_body={body_name!r} is not a body of the model; "
                             f"choose one of {', '.join(names)}") from exc
        if "base_mass" in self.ranges:
            low_mass = model.body_mass[self.base_body] * self.ranges.get("mass_scale", (1.0, 1.0))[0]
            if low_mass + self.ranges["base_mass"][0] <= 0:
                raise ValueError(f"{spec.source}: base_mass={list(self.ranges['base_mass'])!r} would make the mass of "
                                 f"{body_name!r} ({model.body_mass[self.base_body]:.3g} kg) non-positive")
        self.model_keys = [k for k in ("friction", "mass_scale", "base_mass", "com_offset", "damping_scale",
                                       "armature_scale", "actuator_strength") if k in self.ranges]
        self.models = [copy.deepcopy(model) for _ in range(self.n)] if self.model_keys else None
        self._scratch = mujoco.MjData(model) if self.model_keys else None
        sizes = {"friction": (), "mass_scale": (model.nbody - 1,), "base_mass": (), "com_offset": (3,),
                 "damping_scale": (model.nv,), "armature_scale": (model.nv,), "actuator_strength": (model.nu,),
                 "action_delay": ()}
        self.sizes = {k: sizes[k] for k in self.ranges}
        self.values = {k: np.zeros((self.n,) + s, dtype=np.int64 if k == "action_delay" else np.float64)
                       for k, s in self.sizes.items()}
        # action delay: a ring of the last D + 1 actions per row (index 0 the newest)
        self.max_delay = int(self.ranges.get("action_delay", (0, 0))[1])
        self.delay = np.zeros(self.n, dtype=np.int64)
        self._history = np.zeros((self.n, self.max_delay + 1, model.nu)) if "action_delay" in self.ranges else None
        # sensor noise: columns of the observation and their half widths
        layout = task.obs_layout
        cols, widths = [], []
        for block, width in spec.sensor_noise.items():
            if block in layout and width > 0:
                idx = np.arange(layout[block].start, layout[block].stop)
                cols.append(idx)
                widths.append(np.full(idx.size, width))
        self.noise_cols = np.concatenate(cols) if cols else None
        self.noise_widths = np.concatenate(widths) if widths else None
        # pushes: only when the task's pusher runs schedules the randomizer owns (task_kwargs_for)
        pusher = getattr(task, "pusher", None)
        self.push = spec.push if (spec.push is not None and pusher is not None and pusher.schedule is not None
                                  and len(pusher.schedule) == 0) else None
        if self.push is not None:
            self.values["push_count"] = np.zeros(self.n, dtype=np.int64)
            self.values["push_impulse_max"] = np.zeros(self.n)
            self.total_mass = float(model.body_subtreemass[0])
            self.episode_seconds = task.max_steps * task.dt

    # ------------------------------------------------------------------ draws
    def draw(self, row: int, rng: np.random.Generator, sim: Any, push_state: Any) -> None:
        """Draw row ``row``'s episode values from ``rng`` and apply them to its model, delay and pushes."""
        for key, shape in self.sizes.items():
            low, high = self.ranges[key]
            if key == "action_delay":
                self.values[key][row] = rng.integers(int(low), int(high) + 1)
            else:
                self.values[key][row] = rng.uniform(low, high, size=shape)
        if self.models is not None:
            self._apply_model(row)
            sim.set_row_model(row, self.models[row])
        if "action_delay" in self.ranges:
            self.delay[row] = self.values["action_delay"][row]
            self._history[row] = self.task.nominal_action
        if self.push is not None:
            schedule = self._push_schedule(rng)
            self.task.pusher.set_schedule(push_state, row, schedule)
            self.values["push_count"][row] = len(schedule)
            self.values["push_impulse_max"][row] = max((math.hypot(j[1], j[2]) for j in schedule), default=0.0)

    def _apply_model(self, row: int) -> None:
        m0, m, v = self.nominal, self.models[row], {k: self.values[k][row] for k in self.model_keys}
        b = self.base_body
        if "friction" in v:
            m.geom_friction[:, 0] = v["friction"]
        mass = m0.body_mass.copy()
        if "mass_scale" in v:
            mass[1:] *= v["mass_scale"]
        if "base_mass" in v:
            mass[b] += v["base_mass"]
        if "mass_scale" in v or "base_mass" in v:
            m.body_mass[:] = mass
            ratio = np.divide(mass, m0.body_mass, out=np.ones_like(mass), where=m0.body_mass > 0)
            m.body_inertia[:] = m0.body_inertia * ratio[:, None]
        if "com_offset" in v:
            m.body_ipos[:] = m0.body_ipos
            m.body_ipos[b] += v["com_offset"]
        if "damping_scale" in v:
            m.dof_damping[:] = m0.dof_damping * v["damping_scale"]
        if "armature_scale" in v:
            m.dof_armature[:] = m0.dof_armature * v["armature_scale"]
        if "actuator_strength" in v:
            k = v["actuator_strength"]
            m.actuator_gainprm[:, 0] = m0.actuator_gainprm[:, 0] * k
            m.actuator_biasprm[:, :3] = m0.actuator_biasprm[:, :3] * k[:, None]
            m.actuator_forcerange[:] = m0.actuator_forcerange * k[:, None]
        mujoco.mj_setConst(m, self._scratch)

    def _push_schedule(self, rng: np.random.Generator) -> list[list[float]]:
        """``[t, J_x, J_y]`` rows of one episode (module docstring)."""
        p, out, t = self.push, [], 0.0
        while True:
            t += rng.uniform(*p.interval)
            if t >= self.episode_seconds:
                return out
            speed = rng.uniform(*p.velocity)
            angle = rng.uniform(0.0, 2.0 * math.pi)
            impulse = self.total_mass * speed
            out.append([t, impulse * math.cos(angle), impulse * math.sin(angle)])

    # ------------------------------------------------------------------ steps
    def delayed(self, action: np.ndarray) -> np.ndarray:
        """The actions the rows' controls use this step: each row's action ``delay`` steps ago."""
        if self._history is None:
            return action
        h = self._history
        h[:, 1:] = h[:, :-1].copy()
        h[:, 0] = action
        return h[np.arange(self.n), self.delay]

    def add_noise(self, obs: np.ndarray, rows: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Add the sensor noise to ``obs`` (len(rows), obs_dim) of batch ``rows``, each from its own generator."""
        if self.noise_cols is None:
            return
        w = self.noise_widths
        for i, row in enumerate(rows):
            obs[i, self.noise_cols] += rngs[int(row)].uniform(-w, w)

    def info(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """``randomization/<key>`` -> the rows' drawn values."""
        return {f"randomization/{k}": v[rows].copy() for k, v in self.values.items()}
