"""BatchCore: a task over N physics states — the one implementation behind both env faces.

The Gymnasium ``Env`` is a BatchCore of one; the native ``VectorEnv`` a BatchCore of N. Each
row owns a ``numpy.random.Generator`` (row i of a vector env seeded with ``seed + i`` is the
single env seeded with ``seed + i``), so same seeds and actions give bit-identical
trajectories on both paths.

Diverging physics (non-finite state or sensors, or MuJoCo's own reset after a bad
acceleration, seen as a jump of the simulation clock) terminates the row with
``info["physics_error"] = True``; its observation is the last finite one and its reward 0.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .sim import BatchSim
from .tasks.base import Task

MAX_JOINT_SPEED = 1.0e3  # rad/s or m/s; beyond this a state is treated as diverged


class BatchCore:
    """Steps, resets and scores N rows of one task."""

    def __init__(self, task: Task, num_envs: int, nthread: int | None = None):
        self.task = task
        self.num_envs = int(num_envs)
        self.sim = BatchSim(task.model, self.num_envs, task.frame_skip, nthread)
        self.rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(self.num_envs)]
        task.allocate(self.num_envs, self.rngs)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.obs = np.zeros((self.num_envs,) + task.observation_space.shape)
        self.nu = task.model.nu
        self._timestep = task.model.opt.timestep
        self._all = np.ones(self.num_envs, dtype=bool)

    def time(self, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Control time of each row (s): steps * dt, exact on both paths."""
        return self.steps[rows] * self.task.dt

    def seed(self, rows: Sequence[int], seeds: Sequence[int | None]) -> None:
        for row, seed in zip(rows, seeds):
            self.rngs[row] = np.random.default_rng(seed)

    def reset_rows(self, rows: np.ndarray) -> np.ndarray:
        """Reset the given rows (in order); return their observations."""
        rows = np.asarray(rows, dtype=np.int64)
        for row in rows:
            qpos, qvel = self.task.reset_row(int(row), self.rngs[row])
            state, sensordata = self.sim.initial_state(qpos, qvel)
            self.sim.set_rows(np.array([row]), state, sensordata)
            self.steps[row] = 0
        self.sim.xfrc[rows] = 0.0
        obs = self.task.observe(self.sim.sensordata[rows], self.time(rows), rows)
        self.obs[rows] = obs
        return obs

    def reset_info(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """The info of freshly reset rows: ZMP read-outs of their initial state, no physics error."""
        zmp, valid, margin, _ = self.task.zmp(self.sim.sensordata[rows])
        return {"zmp": zmp, "zmp_valid": valid, "zmp_margin": margin,
                "physics_error": np.zeros(len(rows), dtype=bool)}

    def check_action(self, action: np.ndarray) -> np.ndarray:
        """Validate a (N, nu) action batch; return it as float64 clipped to [-1, 1]. Raise on
        wrong shape or non-finite values. One reduction decides finiteness: a sum of finite values
        is finite unless it overflows, and only then (or for a real NaN/inf) the exact check runs."""
        action = np.asarray(action)
        if action.shape != (self.num_envs, self.nu):
            raise ValueError(f"action has shape {action.shape}; expected {(self.num_envs, self.nu)} "
                             f"(num_envs, action dim) in [-1, 1]")
        if action.dtype.kind not in "fiu":
            raise TypeError(f"action dtype {action.dtype} is not a real number type")
        if action.dtype.kind == "f" and not math.isfinite(action.sum()) and not np.isfinite(action).all():
            bad = np.argwhere(~np.isfinite(action))[0]
            raise ValueError(f"action contains NaN or inf (env {bad[0]}, component {bad[1]}: "
                             f"{action[tuple(bad)]}); actions must be finite, in [-1, 1]")
        clipped = np.minimum(action, 1.0, dtype=np.float64)   # a fresh array: callers may keep it
        return np.maximum(clipped, -1.0, out=clipped)

    def step(self, action: np.ndarray, active: np.ndarray | None = None) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Step every row with ``action`` (N, nu). Rows not ``active`` are stepped but their
        results are meaningless (the caller resets them); they draw no random numbers."""
        action = self.check_action(action)
        active = self._all if active is None else active
        task, sim = self.task, self.sim
        task.apply_pushes(self.time(), sim.xfrc, active)
        sim.step(action)
        self.steps += 1
        t = self.time()
        sensordata = sim.sensordata
        error = self._diverged(t)
        any_error = bool(error.any())
        if any_error:
            sensordata = np.where(error[:, None], 0.0, np.nan_to_num(sensordata))
        reward, terminated, info = task.evaluate(sensordata, action, t)
        obs = task.observe(sensordata, t)
        if any_error:
            obs[error] = self.obs[error]
            reward = np.where(error, 0.0, reward)
            for key in info:
                if key.startswith("reward/"):
                    info[key] = np.where(error, 0.0, info[key])
            terminated = terminated | error
        truncated = (self.steps >= task.max_steps) & ~terminated
        info["physics_error"] = error
        self.obs[:] = obs
        return obs, reward, terminated, truncated, info

    def _diverged(self, t: np.ndarray) -> np.ndarray:
        """Rows whose state or sensors are non-finite, whose clock jumped (MuJoCo's reset after a
        bad acceleration) or whose speed exceeds :data:`MAX_JOINT_SPEED`. Finiteness is read from
        row sums (NaN and inf propagate), with the exact test only for rows whose sum is not finite."""
        sim = self.sim
        state, sensordata = sim.state, sim.sensordata
        finite = np.isfinite(state.sum(axis=1) + sensordata.sum(axis=1))
        if not finite.all():   # a non-finite entry, or an overflowing sum of finite ones
            finite = np.isfinite(state).all(axis=1) & np.isfinite(sensordata).all(axis=1)
        ok = finite & (np.abs(state[:, 0] - t) < 0.5 * self._timestep)
        ok &= np.abs(sim.qvel()).max(axis=1) < MAX_JOINT_SPEED    # False for NaN too
        return ~ok

    def close(self) -> None:
        self.sim.close()
        self.task.close()
