"""BatchSim: N physics states of one MuJoCo model stepped together.

One control step is "set ctrl (and the applied body wrenches), step ``frame_skip`` times"; optionally some
actuators' ctrl ramps linearly from the previous control step's over the ``frame_skip`` physics steps
(:func:`ramped_controls`, one ``mj_step`` per ctrl value, on both paths).
Each row of the batch is a complete ``mjSTATE_INTEGRATION`` state (MuJoCo manual,
"Simulation > State"): time, qpos, qvel, act, actuator history, the constraint solver's
warm start ``qacc_warmstart``, ctrl and ``xfrc_applied``. A control step loads a row into an
``MjData``, calls ``mj_step`` ``frame_skip`` times and saves the row back, so the warm start
carries across control steps exactly as in a plain ``mj_step`` loop on one ``MjData``.

* N > 1: :class:`mujoco.batch.Batch` steps the rows on its thread pool. Its results are
  bit-identical to a loop over one ``MjData`` per row at any thread count (the row holds all
  the state ``mj_step`` reads), so trajectories do not depend on the thread count.
* N = 1: the calling thread does the same load / ``mj_step`` / save on one ``MjData``
  directly (no batching overhead); bit-identical to the batched path (tested).

Read-outs are MuJoCo sensors only (``sensordata``). After a step they are the values of
the last substep's forward pass — MuJoCo's usual convention for ``mj_step``.

The batch steps its own copy of the model (taken at construction): change a model before
building the sim, not after. Per-row model variants (domain randomization, :mod:`biped_envs.randomization`)
go through :meth:`BatchSim.set_row_model`: row i then steps its own MjModel (same size signature), through
``mujoco.batch.Batch.set_models`` for N > 1 and directly for N = 1, so both paths stay bit-identical.
"""

from __future__ import annotations

import os
from typing import Any

import mujoco
import numpy as np
from mujoco import batch as mj_batch

#: the exposed ``state`` rows (time, qpos, qvel, act, history), for ``mj_setState`` by callers
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
#: what a batch row holds: everything ``mj_step`` reads, the warm start included
ROW_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED

#: Cost model of one ``mj_step`` (seconds) for :func:`default_threads`:
#: ``STEP_SECONDS_BASE + STEP_SECONDS_PER_DOF * nv``. Fitted to ``mj_step`` timings from the
#: reference pose on a shared 2-core x86-64 VM with mujoco 4.0.1 (2026-12-15): AnklePrototype
#: and DoublePendulum (nv = 2, no contacts) 5.5-6.8 us, TEOBalance/TEOSquat (nv = 18, 4 foot
#: contacts) 35-44 us.
STEP_SECONDS_BASE = 1.5e-6
STEP_SECONDS_PER_DOF = 2.2e-6

#: A control step's physics (all rows, single-threaded, by the cost model) must cost at least
#: this before worker threads pay. On that VM waking a thread pool cost ~0.4 ms per call, and
#: ``biped bench`` found 2 threads 0.35-0.65x of the calling thread for the pendulums at N <= 64;
#: the bar sits above the costliest of those calls (AnklePrototype, N = 64, frame skip 5:
#: ~1.9 ms by the cost model) and below TEOBalance at N = 16 (~6.6 ms).
THREAD_MIN_CALL_SECONDS = 2.5e-3


def step_seconds_estimate(model: mujoco.MjModel) -> float:
    """Estimated wall time of one ``mj_step`` of ``model``: :data:`STEP_SECONDS_BASE` +
    :data:`STEP_SECONDS_PER_DOF` * nv. A deterministic function of the model."""
    return STEP_SECONDS_BASE + STEP_SECONDS_PER_DOF * model.nv


def default_threads(model: mujoco.MjModel, nbatch: int, frame_skip: int, cpus: int | None = None) -> int:
    """Threads for ``nbatch`` rows: 0 (the calling thread only) unless one control step's physics,
    ``nbatch * frame_skip * step_seconds_estimate(model)``, reaches :data:`THREAD_MIN_CALL_SECONDS`;
    then ``min(nbatch, cpus)`` (``cpus`` defaults to ``os.cpu_count()``). Deterministic: no timing
    at run time. Trajectories do not depend on the choice, only speed does."""
    cpus = (os.cpu_count() or 1) if cpus is None else int(cpus)
    if nbatch <= 1 or cpus <= 1:
        return 0
    call = nbatch * frame_skip * step_seconds_estimate(model)
    return min(nbatch, cpus) if call >= THREAD_MIN_CALL_SECONDS else 0


def ramped_controls(start: np.ndarray, end: np.ndarray, ramped: np.ndarray, nsub: int) -> np.ndarray:
    """(nsub, N, nu) ctrl of the physics steps of one control step whose ``ramped`` actuators (mask (nu,)) go
    linearly from ``start`` (N, nu; the previous control step's ctrl) to ``end`` (N, nu):
    ``u_i = (1 - i / nsub) start + (i / nsub) end`` at physics step i = 1 .. nsub, so the last physics step
    holds ``end`` exactly; the other actuators hold ``end`` throughout (the zero-order hold).  Elementwise,
    so every row gets the same bits whatever the batch size."""
    out = np.empty((nsub,) + np.shape(end))
    for i in range(1, nsub):
        w = i / nsub
        out[i - 1] = np.where(ramped, (1.0 - w) * start + w * end, end)
    out[nsub - 1] = end
    return out


def _component(model: mujoco.MjModel, bit: mujoco.mjtState) -> slice:
    """Where state component ``bit`` lies in a ``ROW_SPEC`` row (components are stored in bit order)."""
    bit = int(bit)
    start = mujoco.mj_stateSize(model, int(ROW_SPEC) & (bit - 1))
    return slice(start, start + mujoco.mj_stateSize(model, bit))


class BatchSim:
    """N copies of one model's physics state.

    Attributes:
        rows: (N, nrow) ``mjSTATE_INTEGRATION`` rows, the authoritative state (warm start included).
        state: (N, nstate) view of ``rows``: the ``mjSTATE_FULLPHYSICS`` state (time, qpos, qvel, act,
            history), usable with ``mj_setState(..., STATE_SPEC)``.
        sensordata: (N, nsensordata) sensor values of the current state.
        xfrc: (N, nbody, 6) view of ``rows``: external wrenches (force, torque in world frame at the
            body CoM) applied during the next step, e.g. pushes.
    """

    def __init__(self, model: mujoco.MjModel, nbatch: int, frame_skip: int, nthread: int | None = None):
        self.model = model
        self.nbatch = int(nbatch)
        self.frame_skip = int(frame_skip)
        self.nthread = default_threads(model, self.nbatch, self.frame_skip) if nthread is None else int(nthread)
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        self.nrow = mujoco.mj_stateSize(model, ROW_SPEC)
        if _component(model, mujoco.mjtState.mjSTATE_HISTORY).stop != self.nstate:
            raise ValueError("BatchSim needs a model without plugin state (its mjSTATE_FULLPHYSICS state "
                             "must be the leading time/qpos/qvel/act/history part of mjSTATE_INTEGRATION)")
        self.control_dt = self.frame_skip * model.opt.timestep
        self.qpos_slice = _component(model, mujoco.mjtState.mjSTATE_QPOS)
        self.qvel_slice = _component(model, mujoco.mjtState.mjSTATE_QVEL)
        self._ctrl_slice = _component(model, mujoco.mjtState.mjSTATE_CTRL)
        self._warm_slice = _component(model, mujoco.mjtState.mjSTATE_WARMSTART)
        xfrc_slice = _component(model, mujoco.mjtState.mjSTATE_XFRC_APPLIED)
        self._scratch = mujoco.MjData(model)
        self._batch: mj_batch.Batch | None = None
        self._data: mujoco.MjData | None = None
        if self.nbatch == 1:
            self._data = mujoco.MjData(model)
            self.rows = np.zeros((1, self.nrow))
            self._batch_sensordata = None
        else:
            self._batch = mj_batch.Batch(model, self.nbatch, nthread=max(1, self.nthread))
            self.rows = self._batch.state
            self._batch_sensordata = self._batch.bind("sensordata")
        self.state = self.rows[:, :self.nstate]
        self.xfrc = self.rows[:, xfrc_slice].reshape(self.nbatch, model.nbody, 6)
        self._ctrl = self.rows[:, self._ctrl_slice]
        self.sensordata = np.zeros((self.nbatch, model.nsensordata))
        self._row0, self._sensordata0 = self.rows[0], self.sensordata[0]
        #: per-row models (None: every row steps ``model``); see :meth:`set_row_model`
        self.row_models: list[mujoco.MjModel] | None = None
        self._models_dirty = False

    def set_row_model(self, row: int, model: mujoco.MjModel) -> None:
        """Row ``row`` steps ``model`` from now on (a model with ``self.model``'s sizes, e.g. an edited copy);
        set it again after editing it in place. The batch picks the models up at its next step."""
        if self.row_models is None:
            self.row_models = [self.model] * self.nbatch
        self.row_models[row] = model
        self._models_dirty = True

    def model_of(self, row: int) -> mujoco.MjModel:
        """The model row ``row`` steps."""
        return self.model if self.row_models is None else self.row_models[row]

    # ------------------------------------------------------------------ state
    def initial_state(self, qpos: np.ndarray, qvel: np.ndarray | None = None,
                      row: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Full physics state (``STATE_SPEC``) and forward-pass sensordata of a configuration (time 0), of
        row ``row``'s model (default: the sim's model)."""
        d = self._scratch
        m = self.model if row is None else self.model_of(row)
        mujoco.mj_resetData(m, d)
        d.qpos[:] = qpos
        if qvel is not None:
            d.qvel[:] = qvel
        mujoco.mj_forward(m, d)
        state = np.empty(self.nstate)
        mujoco.mj_getState(m, d, state, STATE_SPEC)
        return state, d.sensordata.copy()

    def set_rows(self, rows: np.ndarray, states: np.ndarray, sensordata: np.ndarray) -> None:
        """Overwrite rows (indices) of the batch with given ``STATE_SPEC`` states and their sensordata;
        their warm start, controls and applied wrenches start from zero (as after ``mj_resetData``)."""
        self.rows[rows] = 0.0
        self.state[rows] = states
        self.sensordata[rows] = sensordata

    def qpos(self) -> np.ndarray:
        return self.state[:, self.qpos_slice]

    def qvel(self) -> np.ndarray:
        return self.state[:, self.qvel_slice]

    def time(self) -> np.ndarray:
        return self.state[:, 0]

    def warmstart(self) -> np.ndarray:
        """(N, nv) view of each row's constraint-solver warm start (``qacc_warmstart``)."""
        return self.rows[:, self._warm_slice]

    # ------------------------------------------------------------------- step
    def step(self, ctrl: np.ndarray, ramp_from: np.ndarray | None = None, ramped: np.ndarray | None = None) -> None:
        """Apply ``ctrl`` (N, nu) and ``self.xfrc`` for ``frame_skip`` physics steps, all rows at once.

        With ``ramp_from`` (N, nu) and the actuator mask ``ramped`` (nu,), the ramped actuators' ctrl instead
        goes linearly from ``ramp_from`` to ``ctrl`` over the control step, one value per physics step
        (:func:`ramped_controls`); the others hold ``ctrl``. The rows end holding ``ctrl`` either way."""
        if self._models_dirty:
            self._sync_models()
        if ramp_from is None:
            self._ctrl[:] = ctrl
            if self._data is not None:
                self._step_one()
            else:
                self._batch.step(nstep=self.frame_skip)
                np.copyto(self.sensordata, self._batch_sensordata)
            return
        for sub in ramped_controls(ramp_from, ctrl, ramped, self.frame_skip):
            self._ctrl[:] = sub
            if self._data is not None:
                self._step_one(1)
            else:
                self._batch.step(nstep=1)
        if self._data is None:
            np.copyto(self.sensordata, self._batch_sensordata)

    def advance(self, nstep: int) -> None:
        """``nstep`` physics steps of every row with the controls and wrenches already in ``rows``,
        in one call on the same path as :meth:`step` (a long-horizon physics reference)."""
        if self._models_dirty:
            self._sync_models()
        if self._data is not None:
            self._step_one(nstep)
        else:
            self._batch.step(nstep=int(nstep))
            np.copyto(self.sensordata, self._batch_sensordata)

    def _step_one(self, nstep: int | None = None) -> None:
        """N = 1: load the row into one MjData, ``mj_step`` ``nstep`` (default ``frame_skip``)
        times, save it back."""
        m, d, row, step = self.model_of(0), self._data, self._row0, mujoco.mj_step
        mujoco.mj_setState(m, d, row, ROW_SPEC)
        for _ in range(self.frame_skip if nstep is None else nstep):
            step(m, d)
        mujoco.mj_getState(m, d, row, ROW_SPEC)
        np.copyto(self._sensordata0, d.sensordata)

    def _sync_models(self) -> None:
        """Hand the per-row models to the batch (N > 1); N = 1 reads ``row_models[0]`` directly."""
        if self._batch is not None:
            self._batch.set_models(self.row_models)
        self._models_dirty = False

    # ---------------------------------------------------------------- pickling
    def __getstate__(self) -> dict[str, Any]:
        return {"model": self.model, "nbatch": self.nbatch, "frame_skip": self.frame_skip,
                "nthread": self.nthread, "rows": np.array(self.rows), "sensordata": self.sensordata.copy(),
                "row_models": self.row_models}

    def __setstate__(self, saved: dict[str, Any]) -> None:
        """Rebuild the thread pool and MjData of a pickled sim, then restore its rows (and per-row models)."""
        self.__init__(saved["model"], saved["nbatch"], saved["frame_skip"], saved["nthread"])
        self.rows[:] = saved["rows"]
        self.sensordata[:] = saved["sensordata"]
        if saved.get("row_models") is not None:
            self.row_models = list(saved["row_models"])
            self._models_dirty = True

    def close(self) -> None:
        self._batch = None
        self._batch_sensordata = None
