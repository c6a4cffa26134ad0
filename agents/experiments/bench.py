"""Throughput bench of a registered ``biped_envs/`` id: env steps per wall second, by stepping mode.

Modes (``steps_per_s`` always counts env steps: one control step of one env = 1):

* ``single``  — ``gym.make(id)``, random actions, reset on termination/truncation (N = 1 only).
* ``sync``    — ``gym.make_vec(id, N, vectorization_mode="sync")`` (Gymnasium's SyncVectorEnv).
* ``async``   — ``gym.make_vec(id, N, vectorization_mode="async")`` (one process per env).
* ``native``  — ``gym.make_vec(id, N)``: the package's own VectorEnv (all N states in one
  ``mujoco.rollout`` call per step).
* ``physics`` — the raw physics limit of exactly the native env's configuration: a fresh
  :class:`~biped_envs.sim.BatchSim` with the native env's model, frame skip, thread count and
  reset rows, advanced over long horizons (chunks of ``physics_chunk`` physics steps per call,
  each chunk from the reset rows) with zero controls; converted to env steps (physics steps /
  frame_skip). native/physics is then the cost of the task code alone.
* ``physics_step`` — the same BatchSim, one control step per call (``BatchSim.step`` with a
  preallocated zero ctrl): the bound for any step API at this N.
* ``physics1`` — a plain ``mj_step`` loop on one ``MjData`` on the calling thread, from the
  single env's reset state (N = 1 only): the bound for a single env.

Gait modes (walking envs only, ``biped_envs/HOAP3Walk-v0`` and ``TEOWalk-v0``; not in the default
set, ask for them with ``modes``): the walking task's own pattern-generator settings (control period,
z_c, preview time, footstep plan), no physics.

* ``preview_tick`` — one :meth:`biped_envs.gait.preview.PreviewController.step` of a ``(2, N)``
  batch (x and y axes of N envs): the preview-window fill and the cart-table update (Kajita et al.
  2003, eq. 12). Reported as ``us_per_tick`` (one call) and ``us_per_axis`` (one call / 2N).
* ``pattern_tick`` — one :meth:`biped_envs.gait.pattern_generator.WalkingPatternGenerator.tick` of N
  rows with the leg IK of both legs included (CoM from the preview controller, feet, phases, the
  analytic 6-DOF leg IK of the task's robot on the pattern's pelvis and soles): ``us_per_tick``
  (all N rows) and ``us_per_row``.

With ``single`` measured, Gymnasium's ``InvertedDoublePendulum-v5`` single env is stepped the
same way as a reference (mode ``"reference:InvertedDoublePendulum-v5"``; skipped with a note if
Gymnasium's MuJoCo envs cannot be made).

Random actions are pre-generated from a seeded generator, so action sampling is not timed. Each
measurement runs ``warmup`` untimed calls, then ``repeats`` timed runs of ``steps`` calls;
``steps_per_s`` is the best run (least disturbed on a busy machine), ``median_steps_per_s`` the
median. Defaults come from ``configs/benchmarks/default.yaml``.

The result is a JSON-serializable dict; :func:`format_table` renders it as text. A
``KeyboardInterrupt`` stops the bench and returns what was measured with ``"interrupted": True``.
"""

from __future__ import annotations

import datetime
import gc
import json
import math
import os
import platform
import statistics
import sys
import time
from dataclasses import asdict, dataclass
from typing import Any, Callable, Sequence

import gymnasium as gym
import mujoco
import numpy as np

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.config import load_settings as load_config
from biped_envs.sim import STATE_SPEC, BatchSim

from ..provenance import versions

MODES: tuple[str, ...] = ("single", "physics1", "sync", "async", "native", "physics", "physics_step")
#: pattern-generator timings of the walking envs (not part of the default ``MODES``)
GAIT_MODES: tuple[str, ...] = ("preview_tick", "pattern_tick")
ALL_MODES: tuple[str, ...] = MODES + GAIT_MODES
REFERENCE_ID = "InvertedDoublePendulum-v5"
REFERENCE_MODE = f"reference:{REFERENCE_ID}"
DEFAULT_CONFIG = "benchmarks/default.yaml"
SETTING_KEYS = ("steps", "warmup", "repeats", "physics_chunk", "seed")
# measurement order within one N: fast ones first, Gymnasium's process-per-env last
_ORDER = ("native", "physics", "physics_step", "sync", "async") + GAIT_MODES


class _Interrupted(Exception):
    """Internal: a KeyboardInterrupt inside a measurement (envs already closed)."""


# ---------------------------------------------------------------------- settings
@dataclass(frozen=True)
class BenchSettings:
    """Bench defaults (``configs/benchmarks/default.yaml``): every key required."""

    steps: int
    warmup: int
    repeats: int
    physics_chunk: int
    seed: int

    def __post_init__(self) -> None:
        for key in SETTING_KEYS:
            _check_count(key, getattr(self, key), low=0 if key in ("warmup", "seed") else 1)


def load_settings(name: str | os.PathLike = DEFAULT_CONFIG) -> dict[str, int]:
    """Bench defaults from a YAML file (a path, or a name inside the packaged configs)."""
    return asdict(load_config(BenchSettings, name))


def _check_count(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}={value!r} must be an integer >= {low}")
    if value < low:
        raise ValueError(f"{name}={value!r} must be >= {low}")
    return int(value)


def registered_ids() -> list[str]:
    """The ``biped_envs/`` ids in Gymnasium's registry."""
    return sorted(k for k in gym.registry if k.startswith("biped_envs/"))


def _check_num_envs(num_envs: Sequence[int]) -> list[int]:
    if isinstance(num_envs, (int, np.integer)) and not isinstance(num_envs, bool):
        num_envs = [num_envs]
    try:
        values = list(num_envs)
    except TypeError:
        raise ValueError(f"num_envs={num_envs!r} must be a sequence of positive integers") from None
    if not values:
        raise ValueError("num_envs is empty; give at least one positive integer")
    out: list[int] = []
    for n in values:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"num_envs entry {n!r} must be a positive integer (got {list(values)!r})")
        if int(n) not in out:
            out.append(int(n))
    return out


def _check_modes(modes: Sequence[str]) -> list[str]:
    if isinstance(modes, str):
        modes = (modes,)
    modes = list(modes)
    bad = [m for m in modes if m not in ALL_MODES]
    if bad:
        raise ValueError(f"unknown mode(s) {', '.join(map(repr, bad))}; allowed: {', '.join(ALL_MODES)}")
    if not modes:
        raise ValueError(f"modes is empty; choose from {', '.join(ALL_MODES)}")
    return [m for m in ALL_MODES if m in modes]


def _jsonable(value: Any) -> Any:
    try:
        json.dumps(value)
        return value
    except (TypeError, ValueError):
        if isinstance(value, dict):
            return {str(k): _jsonable(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [_jsonable(v) for v in value]
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, np.generic):
            return value.item()
        return repr(value)


# ----------------------------------------------------------------- description
def _loadavg() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def machine_info() -> dict[str, Any]:
    processor = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    processor = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {"platform": platform.platform(), "machine": platform.machine(), "processor": processor,
            "cpu_count": os.cpu_count(), "cpu_usable": usable,
            "python": platform.python_version(), "python_implementation": platform.python_implementation(),
            "loadavg_start": _loadavg()}


#: bench JSON key -> distribution name (the machine record holds the Python version)
BENCH_PACKAGES = {"biped_envs": "biped-envs", "mujoco": "mujoco", "gymnasium": "gymnasium", "numpy": "numpy"}


# ---------------------------------------------------------------- measurements
def _timed_runs(run: Callable[[], float], repeats: int) -> list[float]:
    """Seconds of ``repeats`` calls of ``run`` (which returns its own elapsed time)."""
    times = []
    for _ in range(repeats):
        gc.collect()
        times.append(run())
    return times


def _summary(mode: str, n: int, env_steps: int, seconds: list[float], **extra: Any) -> dict[str, Any]:
    rates = [env_steps / s if s > 0 else math.inf for s in seconds]
    best = max(rates)
    return {"mode": mode, "num_envs": n, "steps_per_s": best,
            "median_steps_per_s": statistics.median(rates),
            "us_per_env_step": 1e6 / best if best > 0 else None,
            "env_steps_per_run": env_steps, "seconds": seconds, "runs_steps_per_s": rates, **extra}


def _close(env: Any) -> None:
    if env is None:
        return
    try:
        env.close()
    except Exception:  # pragma: no cover - best effort (e.g. an interrupted AsyncVectorEnv)
        try:
            env.close(terminate=True)
        except Exception:
            pass


def _bench_single(make: Callable[[], gym.Env], mode: str, steps: int, warmup: int, repeats: int,
                  seed: int) -> dict[str, Any]:
    env = None
    try:
        env = make()
        space = env.action_space
        rng = np.random.default_rng(seed)
        actions = rng.uniform(space.low, space.high, size=(warmup + steps,) + space.shape).astype(space.dtype)
        env.reset(seed=seed)
        episodes = [0]

        def loop(acts: np.ndarray) -> float:
            step, reset = env.step, env.reset
            t0 = time.perf_counter()
            for a in acts:
                _, _, terminated, truncated, _ = step(a)
                if terminated or truncated:
                    reset()
                    episodes[0] += 1
            return time.perf_counter() - t0

        loop(actions[:warmup])
        timed = actions[warmup:]
        episodes[0] = 0
        seconds = _timed_runs(lambda: loop(timed), repeats)
        return _summary(mode, 1, steps, seconds, resets=episodes[0])
    except KeyboardInterrupt:
        raise _Interrupted from None
    finally:
        _close(env)


def _bench_vector(make: Callable[[], gym.vector.VectorEnv], mode: str, n: int, steps: int, warmup: int,
                  repeats: int, seed: int) -> dict[str, Any]:
    env = None
    try:
        env = make()
        space = env.single_action_space
        rng = np.random.default_rng(seed)
        actions = rng.uniform(space.low, space.high, size=(warmup + steps, n) + space.shape).astype(space.dtype)
        env.reset(seed=seed)

        def loop(acts: np.ndarray) -> float:  # vector envs reset ended rows themselves
            step = env.step
            t0 = time.perf_counter()
            for a in acts:
                step(a)
            return time.perf_counter() - t0

        loop(actions[:warmup])
        timed = actions[warmup:]
        seconds = _timed_runs(lambda: loop(timed), repeats)
        extra: dict[str, Any] = {}
        if mode == "native":
            extra["nthread"] = int(env.unwrapped.core.sim.nthread)
        return _summary(mode, n, n * steps, seconds, **extra)
    except KeyboardInterrupt:
        raise _Interrupted from None
    finally:
        _close(env)


def _native_sim(env_id: str, env_kwargs: dict, n: int, seed: int) -> tuple[BatchSim, np.ndarray]:
    """A fresh :class:`BatchSim` with the native vector env's model, frame skip and thread count,
    and the env's reset rows (seeded ``seed``): the exact physics configuration ``native`` steps."""
    venv = gym.make_vec(env_id, num_envs=n, **env_kwargs)
    try:
        base = venv.unwrapped
        try:
            model, frame_skip, nthread = base.task.model, int(base.task.frame_skip), int(base.core.sim.nthread)
        except AttributeError as exc:
            raise TypeError(f"{env_id}: native vector env {type(base).__name__} has no task.model / "
                            f"task.frame_skip / core.sim.nthread") from exc
        venv.reset(seed=seed)
        rows = np.array(base.core.sim.rows, dtype=np.float64, copy=True)
    finally:
        _close(venv)
    return BatchSim(model, n, frame_skip, nthread), rows


def _bench_physics(env_id: str, env_kwargs: dict, mode: str, n: int, steps: int, warmup: int, repeats: int,
                   chunk: int, seed: int) -> dict[str, Any]:
    """Modes ``physics`` (long horizons: ``chunk`` physics steps per call, each chunk from the reset
    rows) and ``physics_step`` (one control step per call): the native env's own BatchSim, zero controls."""
    sim = None
    try:
        sim, initial = _native_sim(env_id, env_kwargs, n, seed)
        fs = sim.frame_skip
        ctrl = np.zeros((n, sim.model.nu))
        if mode == "physics":
            chunk = max(fs, (min(chunk, steps * fs) // fs) * fs)
            nchunks = -(-steps * fs // chunk)

            def loop(count: int) -> float:
                advance, rows, elapsed = sim.advance, sim.rows, 0.0
                for _ in range(count):
                    rows[:] = initial
                    t0 = time.perf_counter()
                    advance(chunk)
                    elapsed += time.perf_counter() - t0
                return elapsed

            loop(max(1, -(-warmup * fs // chunk)) if warmup > 0 else 0)
            seconds = _timed_runs(lambda: loop(nchunks), repeats)
            physics_steps = nchunks * chunk
            extra = {"chunk": chunk}
        else:
            def loop(count: int) -> float:
                step = sim.step
                sim.rows[:] = initial
                t0 = time.perf_counter()
                for _ in range(count):
                    step(ctrl)
                return time.perf_counter() - t0

            loop(warmup)
            seconds = _timed_runs(lambda: loop(steps), repeats)
            physics_steps = steps * fs
        finite = bool(np.isfinite(sim.rows).all())
        return _summary(mode, n, n * physics_steps // fs, seconds, nthread=sim.nthread, frame_skip=fs,
                        physics_steps_per_row=physics_steps, state_finite=finite, **extra if mode == "physics" else {})
    except KeyboardInterrupt:
        raise _Interrupted from None
    finally:
        if sim is not None:
            sim.close()


def _bench_physics1(env_id: str, env_kwargs: dict, steps: int, warmup: int, repeats: int,
                    seed: int) -> dict[str, Any]:
    """Mode ``physics1``: a plain ``mj_step`` loop on one MjData, calling thread, zero controls, from
    the single env's reset state; ``steps`` control steps (``steps * frame_skip`` physics steps)."""
    env = None
    try:
        env = gym.make(env_id, **env_kwargs)
        env.reset(seed=seed)
        base = env.unwrapped
        model, fs = base.task.model, int(base.task.frame_skip)
        initial = np.array(base.core.sim.state[0], copy=True)
        data = mujoco.MjData(model)

        def loop(count: int) -> float:
            mujoco.mj_resetData(model, data)
            mujoco.mj_setState(model, data, initial, STATE_SPEC)
            step, total = mujoco.mj_step, count * fs
            t0 = time.perf_counter()
            for _ in range(total):
                step(model, data)
            return time.perf_counter() - t0

        loop(warmup)
        seconds = _timed_runs(lambda: loop(steps), repeats)
        return _summary("physics1", 1, steps, seconds, nthread=0, frame_skip=fs,
                        physics_steps_per_row=steps * fs, state_finite=bool(np.isfinite(data.qpos).all()))
    except KeyboardInterrupt:
        raise _Interrupted from None
    finally:
        _close(env)


def _walk_task(env_id: str, env_kwargs: dict) -> Any:
    """The walking task of ``env_id`` (its plan, pattern parameters and leg geometry), or ``None``."""
    from biped_envs.tasks.walk import WalkTask

    env = gym.make(env_id, **env_kwargs)
    try:
        task = env.unwrapped.task
    finally:
        _close(env)
    return task if isinstance(task, WalkTask) else None


def _bench_gait(task: Any, mode: str, n: int, steps: int, warmup: int, repeats: int) -> dict[str, Any]:
    """Modes ``preview_tick`` and ``pattern_tick`` (module docstring) on the walking task ``task``."""
    from biped_envs.gait import PreviewController, WalkingPatternGenerator
    from biped_envs.gait.footsteps import LEFT, RIGHT
    from biped_envs.tasks.walk import legs_ik

    try:
        gains = task.gait.gains()
        if mode == "preview_tick":
            ctrl = PreviewController(gains, (2, n))
            window = np.zeros((2, n, gains.n_preview + 1))
            window[...] = np.linspace(0.0, 0.1, gains.n_preview + 1)

            def loop(count: int) -> float:
                step = ctrl.step
                ctrl.reset()
                t0 = time.perf_counter()
                for _ in range(count):
                    step(window)
                return time.perf_counter() - t0
            extra: dict[str, Any] = {"axes": 2 * n, "n_preview": gains.n_preview}
        else:
            sides = np.array([RIGHT, LEFT])

            def ik(com: np.ndarray, yaw: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
                soles = feet.copy()
                soles[..., :2] = task.sole_centres(feet[..., :2], feet_yaw, sides)
                return legs_ik(task.geoms, task.pelvis_reference(com, yaw), yaw, soles, feet_yaw)

            gen = WalkingPatternGenerator(task.plan, task.gait, n, ik=ik)

            def loop(count: int) -> float:
                tick = gen.tick
                t0 = time.perf_counter()
                for _ in range(count):
                    if gen.k[0] >= gen.n_ticks:    # walk the plan again (reset is not timed)
                        elapsed = time.perf_counter() - t0
                        gen.reset()
                        t0 = time.perf_counter() - elapsed
                    tick()
                return time.perf_counter() - t0
            extra = {"joints": 12, "plan_ticks": gen.n_ticks, "n_preview": gains.n_preview}
        loop(warmup)
        seconds = _timed_runs(lambda: loop(steps), repeats)
        out = _summary(mode, n, n * steps, seconds, **extra)
        best = min(seconds) / steps * 1e6
        out["us_per_tick"] = best
        if mode == "preview_tick":
            out["us_per_axis"] = best / (2 * n)
        else:
            out["us_per_row"] = best / n
        return out
    except KeyboardInterrupt:
        raise _Interrupted from None


# ------------------------------------------------------------------------- run
def _ratios(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    best = {(r["mode"], r["num_envs"]): r["steps_per_s"] for r in results}
    ns = sorted({r["num_envs"] for r in results})
    out = []
    for n in ns:
        entry: dict[str, Any] = {"num_envs": n}
        native = best.get(("native", n))
        for key, other in (("native_over_sync", "sync"), ("native_over_async", "async"),
                           ("native_over_physics", "physics"), ("native_over_physics_step", "physics_step")):
            if native is not None and best.get((other, n)):
                entry[key] = native / best[(other, n)]
        if n == 1:
            single = best.get(("single", 1))
            if single is not None and best.get((REFERENCE_MODE, 1)):
                entry["single_over_reference"] = single / best[(REFERENCE_MODE, 1)]
            if single is not None and best.get(("physics1", 1)):
                entry["single_over_physics1"] = single / best[("physics1", 1)]
            if single is not None and native is not None:
                entry["single_over_native"] = single / native
        if len(entry) > 1:
            out.append(entry)
    return out


def run_bench(env_id: str, num_envs: Sequence[int], steps: int | None = None, warmup: int | None = None,
              repeats: int | None = None, env_kwargs: dict | None = None,
              modes: Sequence[str] = MODES, progress: bool = True, *,
              physics_chunk: int | None = None, seed: int | None = None,
              config: str | os.PathLike = DEFAULT_CONFIG) -> dict[str, Any]:
    """Measure env steps per second of ``env_id`` for each mode and each N in ``num_envs``.

    ``steps`` (step() calls per timed run), ``warmup``, ``repeats``, ``physics_chunk`` and
    ``seed`` default to the values in ``config`` (``configs/benchmarks/default.yaml``).
    Returns ``{"env", "env_kwargs", "machine", "versions", "settings", "results", "ratios",
    "notes", "interrupted"}``; each result has ``mode``, ``num_envs``, ``steps_per_s`` (best of
    the repeats) and ``median_steps_per_s``; ``ratios`` has, per N, ``native_over_sync``,
    ``native_over_async``, ``native_over_physics``, ``native_over_physics_step`` and at N = 1
    ``single_over_reference``, ``single_over_physics1`` and ``single_over_native`` (each where
    both of its modes were measured). The gait modes (:data:`GAIT_MODES`, walking envs only; skipped with a
    note otherwise) add ``us_per_tick`` and ``us_per_axis`` (``preview_tick``) or ``us_per_row``
    (``pattern_tick``) to their results.

    Raises ValueError for an unregistered id (listing the ``biped_envs/`` ids), a non-positive
    or non-integer N, unknown modes or bad settings.
    """
    ids = registered_ids()
    if env_id not in ids:
        raise ValueError(f"unknown env id {env_id!r}; registered: {', '.join(ids)}")
    ns = _check_num_envs(num_envs)
    modes = _check_modes(modes)
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs={env_kwargs!r} must be a dict or None")
    env_kwargs = dict(env_kwargs or {})
    defaults = load_settings(config)
    given = {"steps": steps, "warmup": warmup, "repeats": repeats, "physics_chunk": physics_chunk, "seed": seed}
    settings = {k: _check_count(k, v, low=0 if k in ("warmup", "seed") else 1) if v is not None else defaults[k]
                for k, v in given.items()}
    steps, warmup, repeats = settings["steps"], settings["warmup"], settings["repeats"]
    chunk, seed = settings["physics_chunk"], settings["seed"]

    plan: list[tuple[str, int]] = []
    walk_task: list[Any] = []           # the walking task, made once for the gait modes
    if "single" in modes:
        plan += [(REFERENCE_MODE, 1), ("single", 1)]
    if "physics1" in modes:
        plan += [("physics1", 1)]
    for n in ns:
        plan += [(m, n) for m in _ORDER if m in modes]

    result: dict[str, Any] = {
        "env": env_id, "env_kwargs": _jsonable(env_kwargs), "machine": machine_info(),
        "versions": versions(BENCH_PACKAGES, python=False, keep_missing=True),
        "settings": {**settings, "modes": modes, "num_envs": ns, "timer": "time.perf_counter",
                     "statistic": f"best of {repeats} runs (median also reported)",
                     "started": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")},
        "results": [], "ratios": [], "notes": [], "interrupted": False,
    }
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(plan), desc=env_id, unit="run", file=sys.stderr, leave=False)
    try:
        for mode, n in plan:
            if bar is not None:
                bar.set_postfix_str(f"{mode} N={n}")
            if mode in GAIT_MODES:
                if not walk_task:
                    walk_task.append(_walk_task(env_id, env_kwargs))
                if walk_task[0] is None:
                    if not any("gait modes" in note for note in result["notes"]):
                        result["notes"].append(f"gait modes skipped: {env_id} is not a walking env")
                    entry = None
                else:
                    entry = _bench_gait(walk_task[0], mode, n, steps, warmup, repeats)
            else:
                entry = _measure(env_id, env_kwargs, mode, n, steps, warmup, repeats, chunk, seed,
                                 result["notes"])
            if entry is not None:
                result["results"].append(entry)
            if bar is not None:
                bar.update(1)
    except (KeyboardInterrupt, _Interrupted):
        result["interrupted"] = True
        result["notes"].append("interrupted (KeyboardInterrupt): partial results")
    finally:
        if bar is not None:
            bar.close()
    result["ratios"] = _ratios(result["results"])
    result["machine"]["loadavg_end"] = _loadavg()
    result["settings"]["finished"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return result


def _measure(env_id: str, env_kwargs: dict, mode: str, n: int, steps: int, warmup: int, repeats: int,
             chunk: int, seed: int, notes: list[str]) -> dict[str, Any] | None:
    if mode == REFERENCE_MODE:
        try:
            probe = gym.make(REFERENCE_ID)
            probe.close()
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # missing gymnasium[mujoco] extras (e.g. imageio), id not registered...
            notes.append(f"reference {REFERENCE_ID} skipped: cannot be made ({type(exc).__name__}: {exc})")
            return None
        return _bench_single(lambda: gym.make(REFERENCE_ID), mode, steps, warmup, repeats, seed)
    if mode == "single":
        return _bench_single(lambda: gym.make(env_id, **env_kwargs), mode, steps, warmup, repeats, seed)
    if mode in ("sync", "async"):
        return _bench_vector(lambda: gym.make_vec(env_id, num_envs=n, vectorization_mode=mode, **env_kwargs),
                             mode, n, steps, warmup, repeats, seed)
    if mode == "native":
        return _bench_vector(lambda: gym.make_vec(env_id, num_envs=n, **env_kwargs),
                             mode, n, steps, warmup, repeats, seed)
    if mode == "physics1":
        return _bench_physics1(env_id, env_kwargs, steps, warmup, repeats, seed)
    return _bench_physics(env_id, env_kwargs, mode, n, steps, warmup, repeats, chunk, seed)


# ----------------------------------------------------------------------- table
def _rate(x: float) -> str:
    return f"{x:,.0f}" if x >= 100 else f"{x:,.1f}"


def format_table(result: dict[str, Any]) -> str:
    """A plain-text table of a :func:`run_bench` result: header, one row per measurement, ratios."""
    m, v, s = result.get("machine", {}), result.get("versions", {}), result.get("settings", {})
    kwargs = result.get("env_kwargs") or {}
    lines = [f"bench: {result.get('env')}" + (f"  kwargs={json.dumps(kwargs)}" if kwargs else "")]
    lines.append(f"machine: {m.get('platform')} | {m.get('processor') or m.get('machine')} | "
                 f"{m.get('cpu_count')} CPUs ({m.get('cpu_usable')} usable) | Python {m.get('python')}")
    lines.append("versions: " + ", ".join(f"{k} {val}" for k, val in v.items()))
    lines.append(f"settings: steps={s.get('steps')} calls/run, warmup={s.get('warmup')}, "
                 f"repeats={s.get('repeats')} (steps/s = best run; median alongside), "
                 f"physics_chunk={s.get('physics_chunk')}, seed={s.get('seed')}")
    if m.get("loadavg_start") is not None:
        lines.append(f"load average (1/5/15 min): {m.get('loadavg_start')} at start, "
                     f"{m.get('loadavg_end')} at end")
    if result.get("interrupted"):
        lines.append("*** INTERRUPTED: partial results ***")
    header = f"{'mode':<36} {'N':>5} {'steps/s':>12} {'median':>12} {'us/step':>9}"
    lines += ["", header, "-" * len(header)]
    for r in result.get("results", []):
        us = r.get("us_per_env_step")
        lines.append(f"{r['mode']:<36} {r['num_envs']:>5} {_rate(r['steps_per_s']):>12} "
                     f"{_rate(r['median_steps_per_s']):>12} {us if us is None else f'{us:.2f}':>9}")
    gait = [r for r in result.get("results", []) if r["mode"] in GAIT_MODES]
    if gait:
        lines += ["", "gait timings (best run):"]
        for r in gait:
            per = (f"{r['us_per_axis']:.2f} us/axis ({r['axes']} axes)" if "us_per_axis" in r
                   else f"{r['us_per_row']:.1f} us/row")
            lines.append(f"  {r['mode']:<13} N={r['num_envs']:<5} {r['us_per_tick']:9.1f} us/tick, {per}, "
                         f"preview {r['n_preview']} samples")
    ratios = result.get("ratios", [])
    if ratios:
        lines += ["", "ratios (best steps/s):"]
        names = {"native_over_sync": "native/sync", "native_over_async": "native/async",
                 "native_over_physics": "native/physics", "native_over_physics_step": "native/physics_step",
                 "single_over_reference": f"single/{REFERENCE_ID}", "single_over_physics1": "single/physics1",
                 "single_over_native": "single/native"}
        for entry in ratios:
            parts = [f"{label} = {entry[key]:.2f}x" for key, label in names.items() if key in entry]
            lines.append(f"  N={entry['num_envs']:<5} " + ", ".join(parts))
    for note in result.get("notes", []):
        lines.append(f"note: {note}")
    return "\n".join(lines)
