"""BatchSim: N physics states of one MuJoCo model stepped together.

One control step is "set ctrl (and the applied body wrenches), step ``frame_skip`` times".
All N rows are stepped by :func:`mujoco.rollout` on a persistent native thread pool with
preallocated outputs; a batch of one runs the very same call on the calling thread, so the
single-env and vector-env paths produce bit-identical trajectories. Every control step
starts the constraint solver from a zero warm start, which makes a row's trajectory
independent of which worker thread (and which ``MjData``) happened to step it.

Read-outs are MuJoCo sensors only (``sensordata``). After a step they are the values of
the last substep's forward pass — MuJoCo's usual convention for ``mj_step``.
"""

from __future__ import annotations

import os
import time

import mujoco
import numpy as np
from mujoco import rollout

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED


#: A control step's physics must cost at least this (single-threaded) before worker threads pay:
#: waking MuJoCo's idle pool costs ~0.4 ms per call on a small 2-core VM (measured with
#: ``agents.bench``: 2 threads were 0.35-0.65x of the calling thread at N <= 64 for the pendulums).
THREAD_MIN_CALL_SECONDS = 1.5e-3


def physics_step_seconds(model: mujoco.MjModel, steps: int = 20) -> float:
    """Wall time of one ``mj_step`` of ``model`` from its reference pose (median of a few tries)."""
    d = mujoco.MjData(model)
    times = []
    for _ in range(3):
        mujoco.mj_resetData(model, d)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, d)
        times.append((time.perf_counter() - start) / steps)
    return sorted(times)[1]


def default_threads(model: mujoco.MjModel, nbatch: int, frame_skip: int) -> int:
    """Worker threads for ``nbatch`` rows: none (the calling thread) unless one control step's
    physics, single-threaded, exceeds :data:`THREAD_MIN_CALL_SECONDS`; then the CPU count (at most
    nbatch). Trajectories do not depend on the thread count (each row is stepped from its own state
    with a zero warm start), so this choice only affects speed."""
    cpus = os.cpu_count() or 1
    if nbatch <= 1 or cpus <= 1:
        return 0
    call = nbatch * frame_skip * physics_step_seconds(model)
    return min(nbatch, cpus) if call >= THREAD_MIN_CALL_SECONDS else 0


class BatchSim:
    """N copies of one model's physics state.

    Attributes:
        state: (N, nstate) full physics state (time, qpos, qvel, act, ...), ``mjSTATE_FULLPHYSICS``.
        sensordata: (N, nsensordata) sensor values of the current state.
        xfrc: (N, nbody, 6) external wrenches (force, torque in world frame at the body CoM) applied
            during the next step, e.g. pushes.
    """

    def __init__(self, model: mujoco.MjModel, nbatch: int, frame_skip: int, nthread: int | None = None):
        self.model = model
        self.nbatch = int(nbatch)
        self.frame_skip = int(frame_skip)
        self.nthread = default_threads(model, self.nbatch, self.frame_skip) if nthread is None else int(nthread)
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self.ncontrol = mujoco.mj_stateSize(model, CONTROL_SPEC)
        self._datas = [mujoco.MjData(model) for _ in range(max(1, self.nthread))]
        self._pool = rollout.Rollout(nthread=self.nthread)
        self._models = [model] * self.nbatch
        # small chunks balance the threads (rows with more contacts take longer); MuJoCo's own default
        self._chunk = max(1, self.nbatch // (10 * max(1, self.nthread)))
        n, fs = self.nbatch, self.frame_skip
        self.state = np.zeros((n, self.nstate))
        self.sensordata = np.zeros((n, model.nsensordata))
        self.xfrc = np.zeros((n, model.nbody, 6))
        self._control = np.zeros((n, fs, self.ncontrol))
        self._warmstart = np.zeros((n, model.nv))
        self._out_state = np.zeros((n, fs, self.nstate))
        self._out_sensor = np.zeros((n, fs, model.nsensordata))
        self._scratch = mujoco.MjData(model)
        self.qpos_slice = slice(1, 1 + model.nq)
        self.qvel_slice = slice(1 + model.nq, 1 + model.nq + model.nv)
        self.control_dt = fs * model.opt.timestep

    # ------------------------------------------------------------------ state
    def initial_state(self, qpos: np.ndarray, qvel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Full physics state and forward-pass sensordata of a configuration (time 0)."""
        d = self._scratch
        mujoco.mj_resetData(self.model, d)
        d.qpos[:] = qpos
        if qvel is not None:
            d.qvel[:] = qvel
        mujoco.mj_forward(self.model, d)
        state = np.empty(self.nstate)
        mujoco.mj_getState(self.model, d, state, STATE_SPEC)
        return state, d.sensordata.copy()

    def set_rows(self, rows: np.ndarray, states: np.ndarray, sensordata: np.ndarray) -> None:
        """Overwrite rows (indices) of the batch with given states and their sensordata."""
        self.state[rows] = states
        self.sensordata[rows] = sensordata

    def qpos(self) -> np.ndarray:
        return self.state[:, self.qpos_slice]

    def qvel(self) -> np.ndarray:
        return self.state[:, self.qvel_slice]

    def time(self) -> np.ndarray:
        return self.state[:, 0]

    # ------------------------------------------------------------------- step
    def step(self, ctrl: np.ndarray) -> None:
        """Apply ``ctrl`` (N, nu) and ``self.xfrc`` for ``frame_skip`` physics steps, all rows at once."""
        nu = self.model.nu
        self._control[:, :, :nu] = ctrl[:, None, :]
        self._control[:, :, nu:] = self.xfrc.reshape(self.nbatch, 1, -1)
        self._warmstart[:] = 0.0
        self._pool.rollout(
            self._models, self._datas, self.state, self._control,
            control_spec=CONTROL_SPEC, skip_checks=True, nstep=self.frame_skip,
            initial_warmstart=self._warmstart, state=self._out_state, sensordata=self._out_sensor,
            chunk_size=self._chunk,
        )
        self.state[:] = self._out_state[:, -1]
        self.sensordata[:] = self._out_sensor[:, -1]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    def __del__(self) -> None:  # pragma: no cover - interpreter shutdown order varies
        try:
            self.close()
        except Exception:
            pass
