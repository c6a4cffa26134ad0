"""BatchCore: a task over N physics states — the one implementation behind both env faces.

The Gymnasium ``Env`` is a BatchCore of one; the native ``VectorEnv`` a BatchCore of N. Everything that changes
during an episode lives in one
:class:`~biped_envs.tasks.state.EpisodeState` (``core.state``: step counters, per-row generators,
previous action and ctrl, push state, reference schedule); the task holds only constants. Each
row owns a ``numpy.random.Generator`` (row i of a vector env seeded with ``seed + i`` is the
single env seeded with ``seed + i``), so same seeds and actions give bit-identical
trajectories on both paths.

One step: the task maps the clipped action to the MuJoCo ctrl (``Task.controls``, e.g. servo targets
around the nominal pose, rate-limited), advances the pushes, the physics runs (the ctrl held over the
control step, or for ``Task.ramped_actuators`` ramped from ``prev_ctrl``), the reference is
computed once and handed to ``observe`` and ``evaluate`` (which only read the state; ``Task.outputs``
runs the three, or a task's fused kernel of them), then the core records ``prev_action`` / ``prev_ctrl``.

Domain randomization (:mod:`biped_envs.randomization`, a task built with a ``randomization`` spec):
at each row's reset the core's :class:`~biped_envs.randomization.Randomizer` draws the row's model
variant, action delay and push schedule from the row's generator before the task's reset draws; each
step the task's controls see the delayed action and the observations get the sensor noise.

Diverging physics (non-finite state or sensors, or MuJoCo's own reset after a bad
acceleration, seen as a jump of the simulation clock) terminates the row with
``info["physics_error"] = True``; its observation is the last finite one and its reward 0.

Pushes: every step's info has ``push_active`` (N,) and ``push_force`` (N, 3), the world force (N) the task's
pusher applied over the step (zeros when none); ``core.state.push_force[row]`` holds the current one
(:mod:`biped_envs.pushes`).

The per-step guards (the action's clip and finiteness check, the divergence test) run through
:data:`GUARDS`: their compiled twins when numba is available (:data:`biped_envs.kernels.AVAILABLE`), else the
NumPy functions; the same results either way (``tests/test_kernels.py``), and the core's one such choice.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple, Sequence

import numpy as np

from . import kernels
from .randomization import Randomizer
from .sim import BatchSim
from .tasks.base import Task
from .tasks.state import EpisodeState

MAX_JOINT_SPEED = 1.0e3  # rad/s or m/s; beyond this a state is treated as diverged


class BatchCore:
    """Steps, resets and scores N rows of one task."""

    def __init__(self, task: Task, num_envs: int, nthread: int | None = None):
        self.task = task
        self.num_envs = int(num_envs)
        self.sim = BatchSim(task.model, self.num_envs, task.frame_skip, nthread)
        self.state: EpisodeState = task.new_state(self.num_envs)
        self.obs = np.zeros((self.num_envs,) + task.observation_space.shape)
        self.nu = int(task.action_space.shape[0])  # the action dim (a task may drive some actuators itself)
        self._timestep = task.model.opt.timestep
        self._all = np.ones(self.num_envs, dtype=bool)
        spec = getattr(task, "randomization", None)
        self.randomizer: Randomizer | None = Randomizer(spec, task, self.num_envs) if spec is not None else None

    @property
    def steps(self) -> np.ndarray:
        """Control steps since each row's reset (``state.step``)."""
        return self.state.step

    def time(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Control time of each row (s): steps * dt, exact on both paths."""
        return self.state.step[rows] * self.task.dt

    def seed(self, rows: Sequence[int], seeds: Sequence[int | None]) -> None:
        for row, seed in zip(rows, seeds):
            self.state.rng[row] = np.random.default_rng(seed)

    def set_push_schedule(self, rows: int | Sequence[int], schedule: object) -> None:
        """Give batch ``rows`` their own deterministic push schedule (``[t, impulse_x, impulse_y]`` triples),
        effective from their next reset; the task must have been built with ``push_schedule``."""
        pusher = getattr(self.task, "pusher", None)
        if pusher is None:
            raise ValueError("set_push_schedule needs a task with pushes (built with push_schedule)")
        pusher.set_schedule(self.state.push, rows, schedule)

    def reset_rows(self, rows: np.ndarray) -> np.ndarray:
        """Reset the given rows (in order); return their observations."""
        rows = np.asarray(rows, dtype=np.int64)
        rz = self.randomizer
        for row in rows:
            if rz is not None:
                rz.draw(int(row), self.state.rng[int(row)], self.sim, self.state.push)
            qpos, qvel = self.task.reset_row(int(row), self.state)
            state, sensordata = self.sim.initial_state(qpos, qvel, int(row))
            self.sim.set_rows(np.array([row]), state, sensordata)
            self.state.step[row] = 0
        self.sim.xfrc[rows] = 0.0
        potential = self.task.potential(self.sim.sensordata[rows])
        if potential is not None:
            self.state.potential[rows] = potential
        ref = self.task.reference(self.state, self.time(rows), rows)
        obs = self.task.observe(self.sim.sensordata[rows], ref)
        if rz is not None:
            rz.add_noise(obs, rows, self.state.rng)
        self.obs[rows] = obs
        return obs

    def reset_info(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """The info of freshly reset rows: ZMP read-outs of their initial state, no physics error, no
        rate-limited command, no push (``push_active`` False, ``push_force`` zeros); with randomization the
        rows' drawn values (``randomization/<name>``)."""
        zmp, valid, margin, _ = self.task.zmp(self.sim.sensordata[rows])
        info = {"zmp": zmp, "zmp_valid": valid, "zmp_margin": margin,
                "physics_error": np.zeros(len(rows), dtype=bool), "speed_saturated": np.zeros(len(rows), dtype=bool),
                "push_active": self.state.push_active[rows].copy(), "push_force": self.state.push_force[rows].copy()}
        info.update(self.task.reset_info(self.state, rows))
        if self.randomizer is not None:
            info.update(self.randomizer.info(rows))
        return info

    def check_action(self, action: np.ndarray) -> np.ndarray:
        """Validate a (N, nu) action batch; return it as a fresh float64 array clipped to [-1, 1]. Raise on
        wrong shape or non-finite values (:func:`clip_action`)."""
        action = np.asarray(action)
        if action.shape != (self.num_envs, self.nu):
            raise ValueError(f"action has shape {action.shape}; expected {(self.num_envs, self.nu)} "
                             f"(num_envs, action dim) in [-1, 1]")
        if action.dtype.kind not in "fiu":
            raise TypeError(f"action dtype {action.dtype} is not a real number type")
        clipped, finite = GUARDS.clip_action(action)
        if not finite:
            bad = np.argwhere(~np.isfinite(action))[0]
            raise ValueError(f"action contains NaN or inf (env {bad[0]}, component {bad[1]}: "
                             f"{action[tuple(bad)]}); actions must be finite, in [-1, 1]")
        return clipped

    def step(self, action: np.ndarray, active: np.ndarray | None = None) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Step every row with ``action`` (N, nu). Rows not ``active`` are stepped but their
        results are meaningless (the caller resets them); they draw no random numbers."""
        action = self.check_action(action)
        active = self._all if active is None else active
        task, sim, st, rz = self.task, self.sim, self.state, self.randomizer
        ctrl, saturated = task.controls(action if rz is None else rz.delayed(action), st)
        task.apply_pushes(st, self.time(), sim.xfrc, active)
        if task.ramped_actuators is None:
            sim.step(ctrl)
        else:   # servo targets interpolated from the previous step's (before prev_ctrl takes this one's)
            sim.step(ctrl, st.prev_ctrl, task.ramped_actuators)
        st.step += 1
        t = self.time()
        sensordata = sim.sensordata
        error = self._diverged(t)
        any_error = bool(error.any())
        if any_error:
            sensordata = np.where(error[:, None], 0.0, np.nan_to_num(sensordata))
        obs, reward, terminated, info = task.outputs(sensordata, action, st, t)
        if rz is not None and rz.noise_cols is not None:
            noisy = np.flatnonzero(active)
            sub = obs[noisy]
            rz.add_noise(sub, noisy, st.rng)
            obs[noisy] = sub
        if "potential" in info:
            st.potential[:] = info["potential"]
        if any_error:
            obs[error] = self.obs[error]
            reward = np.where(error, 0.0, reward)
            for key in info:
                if key.startswith("reward/"):
                    info[key] = np.where(error, 0.0, info[key])
            terminated = terminated | error
        st.prev_action[:] = action
        st.prev_ctrl[:] = ctrl
        truncated = (self.steps >= task.max_steps) & ~terminated
        self.obs[:] = obs
        info["physics_error"] = error
        info["speed_saturated"] = saturated
        info["push_active"] = st.push_active.copy()
        info["push_force"] = st.push_force.copy()
        return obs, reward, terminated, truncated, info

    def _diverged(self, t: np.ndarray) -> np.ndarray:
        """Rows whose state or sensors are non-finite, whose clock is off t (MuJoCo's reset after a bad
        acceleration) or whose speed exceeds :data:`MAX_JOINT_SPEED` (:func:`diverged_rows`)."""
        sim = self.sim
        qv = sim.qvel_slice
        return GUARDS.diverged_rows(sim.state, sim.sensordata, t, 0.5 * self._timestep, qv.start, qv.stop,
                                    MAX_JOINT_SPEED)

    def close(self) -> None:
        self.sim.close()
        self.task.close()


# ------------------------------------------------------------------------------------------ per-step guards
def clip_action(action: np.ndarray) -> tuple[np.ndarray, bool]:
    """(a fresh float64 copy of the real (N, nu) ``action`` clipped to [-1, 1]: ``minimum(., 1)`` then
    ``maximum(., -1)``, whether every entry is finite). One reduction decides finiteness: a sum of finite
    values is finite unless it overflows, and only then (or for a real NaN/inf) the exact check runs."""
    finite = action.dtype.kind != "f" or math.isfinite(action.sum()) or bool(np.isfinite(action).all())
    clipped = np.minimum(action, 1.0, dtype=np.float64)
    return np.maximum(clipped, -1.0, out=clipped), finite


def diverged_rows(state: np.ndarray, sensordata: np.ndarray, t: np.ndarray, max_clock_error: float,
                  qvel_start: int, qvel_stop: int, max_speed: float) -> np.ndarray:
    """Rows (N,) whose ``state`` or ``sensordata`` hold a non-finite value, whose clock ``state[:, 0]`` is off
    t by ``max_clock_error`` or more, or whose joint speed (``state[:, qvel_start:qvel_stop]``) reaches
    ``max_speed`` or is NaN. Finiteness is read from row sums (NaN and inf propagate), with the exact test
    only where a sum is not finite (a non-finite entry, or an overflowing sum of finite ones)."""
    finite = np.isfinite(state.sum(axis=1) + sensordata.sum(axis=1))
    if not finite.all():
        finite = np.isfinite(state).all(axis=1) & np.isfinite(sensordata).all(axis=1)
    ok = finite & (np.abs(state[:, 0] - t) < max_clock_error)
    ok &= np.abs(state[:, qvel_start:qvel_stop]).max(axis=1) < max_speed    # False for NaN too
    return ~ok


@kernels.jit
def _clip_compiled(action: np.ndarray) -> tuple[np.ndarray, bool]:
    """:func:`clip_action` of a float32/float64 action in one compiled pass (the same values)."""
    n, m = action.shape
    out = np.empty((n, m))
    finite = True
    for i in range(n):
        for j in range(m):
            a = np.float64(action[i, j])
            if not math.isfinite(a):
                finite = False
            out[i, j] = kernels.maximum(kernels.minimum(a, 1.0), -1.0)
    return out, finite


@kernels.jit
def _diverged_compiled(state: np.ndarray, sensordata: np.ndarray, t: np.ndarray, max_clock_error: float,
                       qvel_start: int, qvel_stop: int, max_speed: float) -> np.ndarray:
    """:func:`diverged_rows` entry by entry in one compiled pass (the same rows)."""
    n = state.shape[0]
    out = np.empty(n, dtype=np.bool_)
    for i in range(n):
        bad = not abs(state[i, 0] - t[i]) < max_clock_error
        for j in range(state.shape[1]):
            if not math.isfinite(state[i, j]):
                bad = True
        for j in range(sensordata.shape[1]):
            if not math.isfinite(sensordata[i, j]):
                bad = True
        for j in range(qvel_start, qvel_stop):
            if not abs(state[i, j]) < max_speed:
                bad = True
        out[i] = bad
    return out


def _clip_action_compiled(action: np.ndarray) -> tuple[np.ndarray, bool]:
    """:func:`clip_action`, compiled for float32/float64 actions (integer ones take the NumPy path)."""
    if action.dtype == np.float64 or action.dtype == np.float32:
        return _clip_compiled(action)
    return clip_action(action)


class Guards(NamedTuple):
    """The per-step guards of :meth:`BatchCore.step`: the action clip and the divergence test."""

    clip_action: Callable[[np.ndarray], tuple[np.ndarray, bool]]
    diverged_rows: Callable[..., np.ndarray]


#: the NumPy guards (the reference)
NUMPY_GUARDS = Guards(clip_action, diverged_rows)
#: their compiled twins: the same results in one pass each. Measured (2-core VM, numba 0.68): the clip 4-8 us and
#: the divergence test 11-30 us less per step at N = 1 and 64, i.e. 3-5 % and 10-20 % of a pendulum step with its
#: compiled task kernel (~110-150 us at N = 1) and 1-2 % and 5-10 % of a DoublePendulum step at N = 64 (~450 us)
COMPILED_GUARDS = Guards(_clip_action_compiled, _diverged_compiled)
#: the guards the core runs: the core's one choice between compiled and NumPy code
GUARDS: Guards = COMPILED_GUARDS if kernels.AVAILABLE else NUMPY_GUARDS
