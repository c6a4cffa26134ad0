"""Push-recovery protocol: the largest recoverable impulse per direction, against the ankle-only bound.

Envs: TEO (push on the pelvis) and the pendulum platforms (push on the config's ``push.body``: the ankle
prototype's pendulum, the double pendulum's lower link). For each push direction (default: the task's
``sweep_directions`` if it has them -- +x and -x for the sagittal double pendulum -- else +x, -x, +y, -y)
the largest recoverable impulse is found by bisection:

* a *trial* is one episode of ``episode_seconds`` (default 4 s) with a single horizontal push of impulse J
  (N s) in that direction on the push body at ``push_time`` (default 1 s), lasting the config's
  ``push.duration`` (constant force J / duration), delivered by the env kwarg ``push_schedule``;
* a trial *recovers* when the episode reaches its time limit without a fall (``terminated`` False: for the
  pendulums a fall or, on a free foot, a tipped foot);
* an impulse is *recoverable* when all ``trials`` seeded trials recover (trial k resets with seed
  ``seed + k``: the env's seeded reset noise on the joints).

The search keeps, per direction, a recoverable ``low`` (0 at first) and an unrecoverable ``high``
(``start`` at first, doubled while it still recovers, at most ``max_doublings`` times), and halves the
bracket until ``high - low <= tol``; the reported maximum recoverable impulse is ``low``. All
directions and trials of one bisection step run as rows of one native vector env (``gym.make_vec``).

The ankle-only bound (docs/sources.md#capture-point; capture point of the LIPM, Pratt et al. 2006): an impulse J gives
the CoM a velocity J / m, the capture point moves J / (m omega), and with the CoP at most at the support-polygon edge
(distance d from the CoM projection along the push, nominal stance) the robot recovers without stepping or
hip motion iff J <= J_max = m omega d, omega = sqrt(g / z_c) with z_c the nominal CoM height. For the
pendulums m is the whole mass (foot included) and d is measured on the one sole; on a clamped foot the bound
is what a free foot of the same size would allow (the clamp itself reacts any torque).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Callable, Sequence

import gymnasium as gym
import numpy as np

from biped_envs.robots.stance import gravity, nominal_stance

from ..provenance import versions

DIRECTIONS: dict[str, float] = {"+x": 0.0, "-x": 180.0, "+y": 90.0, "-y": 270.0}


def _direction_deg(d: str | float) -> float:
    if isinstance(d, str):
        if d not in DIRECTIONS:
            raise ValueError(f"direction {d!r} is not known; use one of {', '.join(DIRECTIONS)} or an angle in deg")
        return DIRECTIONS[d]
    if isinstance(d, bool) or not isinstance(d, (int, float)) or not math.isfinite(d):
        raise ValueError(f"direction {d!r} must be one of {', '.join(DIRECTIONS)} or a finite angle in deg")
    return float(d)


def _ray_to_polygon(point: np.ndarray, direction: np.ndarray, verts: np.ndarray) -> float:
    """Distance from ``point`` (inside) along unit ``direction`` to the edge of convex polygon ``verts`` (K, 2)."""
    best = math.inf
    k = len(verts)
    for i in range(k):
        a, b = verts[i], verts[(i + 1) % k]
        e = b - a
        den = direction[0] * (-e[1]) - direction[1] * (-e[0])
        if abs(den) < 1e-15:
            continue
        r = a - point
        t = (r[0] * (-e[1]) - r[1] * (-e[0])) / den      # distance along the ray
        s = (direction[0] * r[1] - direction[1] * r[0]) / den  # position along the edge
        if t >= 0.0 and -1e-12 <= s <= 1.0 + 1e-12:
            best = min(best, t)
    return best


def ankle_only_bounds(task: Any, directions: Sequence[str | float] = tuple(DIRECTIONS)) -> dict[str, dict[str, float]]:
    """Per direction: d (m, CoM projection to the support-polygon edge, nominal stance), omega, J_max = m omega d."""
    stance = nominal_stance(task.model, task.standing_qpos, task.spec.feet)
    verts, com = stance.support_polygon, stance.com
    z_c = stance.com_height
    omega = math.sqrt(gravity(task.model) / z_c)
    mass = stance.mass
    out = {}
    for d in directions:
        ang = math.radians(_direction_deg(d))
        u = np.array([math.cos(ang), math.sin(ang)])
        dist = _ray_to_polygon(com[:2], u, verts)
        out[str(d)] = {"angle_deg": math.degrees(ang), "d": dist, "omega": omega, "z_c": z_c, "mass": mass,
                       "j_max": mass * omega * dist}
    return out


def leg_length(model: Any, qpos: np.ndarray) -> float | None:
    """Hip-to-sole height (m) in the pose ``qpos``: the right hip pitch axis above the right sole site (None for
    a model without legs, the pendulums)."""
    import mujoco

    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "right_hip_pitch") < 0:
        return None
    sites = [model.site(i).name for i in range(model.nsite)]
    sole = next((n for n in sites if n.startswith("right") and "sole" in n), None)
    if sole is None:
        return None
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return float(data.joint("right_hip_pitch").xanchor[2] - data.site(sole).xpos[2])


def capture_point_jump(task: Any) -> tuple[float, float, float | None]:
    """``(mass, omega, leg)``: the capture point jumps ``J / (mass omega)`` under an impulse J (LIPM, Pratt et al.
    2006); ``leg`` is :func:`leg_length` in the task's stance (None without legs). Standing tasks: their nominal
    stance; walking tasks: the pattern's CoM height and the start stance."""
    model = task.model
    if hasattr(task, "plan"):                                    # walking: the cart-table height of the pattern
        mass = float(model.body_subtreemass[1])
        z_c = float(task.settings.com_height)
        qpos = task.start_qpos
    else:
        stance = nominal_stance(model, task.standing_qpos, task.spec.feet)
        mass, z_c, qpos = stance.mass, stance.com_height, task.standing_qpos
    return mass, math.sqrt(gravity(model) / z_c), leg_length(model, qpos)


def sweepable_envs() -> list[str]:
    """The registered ids whose envs take the ``push_schedule`` kwarg (the ones a push sweep can drive)."""
    import biped_envs

    out = []
    for env_id in biped_envs.ENV_IDS:
        try:
            gym.make(env_id, push_schedule=[]).close()
        except TypeError:
            continue
        out.append(env_id)
    return out


def run_trials(venv: Any, policy: Any, impulses: np.ndarray, seeds: Sequence[int],
               push_time: float | np.ndarray) -> np.ndarray:
    """One episode per row of ``venv`` with one push ``impulses[row]`` (N s, (R, 2)) at ``push_time`` (s; one
    time, or one per row).

    Returns (R,) bool: the row reached its time limit without a fall. ``venv.num_envs`` must equal R.
    """
    core = venv.unwrapped.core
    n = venv.num_envs
    impulses = np.asarray(impulses, dtype=np.float64).reshape(n, 2)
    times = np.broadcast_to(np.asarray(push_time, dtype=np.float64), (n,))
    for row in range(n):
        core.set_push_schedule(row, [[float(times[row]), impulses[row, 0], impulses[row, 1]]])
    obs, _ = venv.reset(seed=[int(s) for s in seeds])
    state, starts = None, np.ones(n, dtype=bool)
    live = np.ones(n, dtype=bool)
    recovered = np.zeros(n, dtype=bool)
    while live.any():
        action, state = policy.predict(obs, state, starts, deterministic=True)
        obs, _, terminated, truncated, _ = venv.step(action)
        newly = live & (terminated | truncated)
        recovered[newly] = truncated[newly] & ~terminated[newly]
        live &= ~newly
        starts = terminated | truncated
    return recovered


def default_directions(env_id: str, env_kwargs: dict | None = None) -> tuple[str, ...]:
    """The push directions of a sweep on ``env_id``: the task's ``sweep_directions``, else +x, -x, +y, -y."""
    env = gym.make(env_id, **dict(env_kwargs or {}))
    try:
        return tuple(getattr(env.unwrapped.task, "sweep_directions", tuple(DIRECTIONS)))
    finally:
        env.close()


def check_push_time(push_time: Any) -> tuple[float, float]:
    """``push_time``: one time (s) or a ``(low, high)`` range, 0 <= low <= high -> ``(low, high)``."""
    pair = tuple(push_time) if isinstance(push_time, (list, tuple)) else (push_time, push_time)
    if len(pair) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                 for v in pair) or not 0.0 <= pair[0] <= pair[1]:
        raise ValueError(f"push_time={push_time!r} must be a time (s) >= 0 or a range low,high with 0 <= low <= high")
    return float(pair[0]), float(pair[1])


def trial_push_times(push_time: tuple[float, float], seed: int, trials: int) -> np.ndarray:
    """Trial ``k``'s push time: uniform in the range from ``numpy.random.default_rng(seed + k)`` (the same for every
    direction and bisection step, so the bisection compares like with like); the time itself for a point range."""
    low, high = push_time
    return np.array([low if high == low else float(np.random.default_rng(seed + k).uniform(low, high))
                     for k in range(trials)])


def push_sweep(env_id: str, policy_factory: Callable[[Any], Any], trials: int = 3, seed: int = 0,
               directions: Sequence[str | float] | None = None, push_time: float | Sequence[float] = 1.0,
               episode_seconds: float | None = None, start: float | None = None, tol: float = 0.25,
               max_doublings: int = 4, env_kwargs: dict | None = None, progress: bool = True) -> dict[str, Any]:
    """Bisection on the recoverable impulse per direction (module docstring); JSON-able result.

    ``directions``: None for :func:`default_directions`. ``push_time``: s, or a ``(low, high)`` range from
    which each trial draws its time (:func:`trial_push_times`: pushes at seeded random phases of a gait).
    ``episode_seconds``: trial length (None: 4 s, or a walking env's own episode, its whole plan).
    ``start``: the first upper bracket (N s); default 2 x the largest ankle-only bound (walking: 4 x the impulse
    that moves the capture point by 10 % of the leg). Interrupting (Ctrl-C) returns the brackets found so far
    with ``"interrupted": True``. Each direction reports ``delta_xi_mm`` (the capture point's jump
    ``J / (m omega)`` at the recovered impulse) and ``leg_fraction`` (that over :func:`leg_length`).
    """
    from tqdm import tqdm

    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials={trials!r} must be an integer >= 1")
    if not (isinstance(tol, (int, float)) and tol > 0):
        raise ValueError(f"tol={tol!r} must be > 0")
    times = check_push_time(push_time)
    if episode_seconds is not None and not (isinstance(episode_seconds, (int, float)) and episode_seconds > 0):
        raise ValueError(f"episode_seconds={episode_seconds!r} must be > 0 s")
    env_kwargs = dict(env_kwargs or {})
    for key in ("pushes", "push_schedule", "episode_seconds"):
        if key in env_kwargs:
            raise ValueError(f"env kwarg {key!r} is set by the push sweep; leave it out")
    kw = {**env_kwargs, "push_schedule": []}
    if episode_seconds is not None:
        kw["episode_seconds"] = float(episode_seconds)
    if directions is None:
        try:
            directions = default_directions(env_id, kw)
        except TypeError as exc:
            if "push_schedule" not in str(exc):
                raise
            directions = tuple(DIRECTIONS)   # the env without deterministic pushes is reported below
    dirs = [str(d) for d in directions]
    if not dirs:
        raise ValueError("directions must not be empty")
    angles = np.radians([_direction_deg(d) for d in directions])
    units = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    nd = len(dirs)
    try:
        venv = gym.make_vec(env_id, num_envs=nd * trials, **kw)
    except TypeError as exc:
        if "push_schedule" not in str(exc):
            raise
        raise ValueError(f"push-sweep needs an env with deterministic pushes (env kwarg push_schedule); "
                         f"{env_id} has none. Supported envs: {', '.join(sweepable_envs())}") from None
    task = venv.unwrapped.task
    walking = hasattr(task, "plan")
    if episode_seconds is None and not walking:
        venv.close()
        kw["episode_seconds"] = episode_seconds = 4.0
        venv = gym.make_vec(env_id, num_envs=nd * trials, **kw)
        task = venv.unwrapped.task
    length = task.max_steps * task.dt
    if not times[1] < length:
        venv.close()
        raise ValueError(f"push_time={push_time!r} must lie in [0, {length:g}) s, the trial length")
    bounds = None if walking else ankle_only_bounds(task, directions)
    mass, omega, leg = capture_point_jump(task)
    policy = policy_factory(venv)
    if start is None:
        start = (2.0 * max(b["j_max"] for b in bounds.values()) if bounds is not None
                 else 4.0 * 0.1 * (leg or task.settings.com_height) * mass * omega)
    push_times = np.tile(trial_push_times(times, seed, trials), nd)
    low = np.zeros(nd)
    high = np.full(nd, float(start))
    bracketed = np.zeros(nd, dtype=bool)     # high is known to be unrecoverable
    doublings = np.zeros(nd, dtype=int)
    seeds = [seed + k for _ in range(nd) for k in range(trials)]
    history: list[dict[str, Any]] = []
    steps_needed = int(max_doublings + 1 + math.ceil(math.log2(max(1.0, start / tol))) + 1)
    bar = tqdm(total=steps_needed, desc=f"push-sweep {env_id}", unit="step", disable=not progress, file=sys.stderr)
    interrupted = False
    try:
        while True:
            active = (~bracketed & (doublings <= max_doublings)) | (bracketed & (high - low > tol))
            if not active.any():
                break
            test = np.where(bracketed, 0.5 * (low + high), high)
            test = np.where(active, test, 0.0)
            impulses = np.repeat(test[:, None] * units, trials, axis=0)
            ok = run_trials(venv, policy, impulses, seeds, push_times).reshape(nd, trials).all(axis=1)
            history.append({"impulse": test.tolist(), "recovered": ok.tolist(), "active": active.tolist()})
            for i in np.flatnonzero(active):
                if not bracketed[i]:
                    if ok[i]:
                        low[i] = high[i]
                        high[i] *= 2.0
                        doublings[i] += 1
                    else:
                        bracketed[i] = True
                elif ok[i]:
                    low[i] = test[i]
                else:
                    high[i] = test[i]
            bar.update(1)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        venv.close()
    rows = []
    for i, d in enumerate(dirs):
        jump = float(low[i]) / (mass * omega)
        row = {"direction": d, "max_recoverable_impulse": float(low[i]), "impulse_ns": float(low[i]),
               "first_unrecoverable": float(high[i]) if bracketed[i] else None, "bracketed": bool(bracketed[i]),
               "delta_xi_mm": 1000.0 * jump, "leg_fraction": None if leg is None else jump / leg,
               "omega": omega, "ankle_only_bound": None, "d": None, "ratio": None}
        if bounds is not None:
            b = bounds[d]
            row.update({"ankle_only_bound": b["j_max"], "d": b["d"],
                        "ratio": float(low[i] / b["j_max"]) if b["j_max"] > 0 else math.inf})
        rows.append(row)
    result = {"env": env_id, "env_kwargs": env_kwargs, "trials": trials, "seed": seed,
              "push_time": times[0] if times[0] == times[1] else list(times),
              "trial_push_times": push_times[:trials].tolist(), "episode_seconds": length,
              "push_duration": task.settings.push.duration, "tol": tol, "start": start, "mass": mass,
              "leg_length": leg, "directions": rows, "history": history, "versions": versions()}
    if interrupted:
        result["interrupted"] = True
    return result


def format_table(result: dict[str, Any]) -> str:
    lines = [f"push sweep  env {result['env']}  policy {result.get('policy', '?')}  trials {result['trials']}  "
             f"seed {result['seed']}  push at {result['push_time']} s for {result['push_duration']} s  "
             f"tol {result['tol']} N s" + ("  (INTERRUPTED: partial)" if result.get("interrupted") else ""),
             f"{'direction':<10}{'max recoverable (N s)':>23}{'dxi (mm)':>10}{'of leg':>8}"
             f"{'ankle-only bound (N s)':>24}{'ratio':>8}{'d (m)':>8}"]

    def num(v: float | None, fmt: str, width: int) -> str:
        return f"{'-':>{width}}" if v is None else f"{v:>{width}{fmt}}"
    for r in result["directions"]:
        mark = "" if r["bracketed"] else " (>=)"
        lines.append(f"{r['direction']:<10}{r['max_recoverable_impulse']:>18.2f}{mark:>5}"
                     f"{r['delta_xi_mm']:>10.1f}{num(r['leg_fraction'], '.2f', 8)}"
                     f"{num(r['ankle_only_bound'], '.2f', 24)}{num(r['ratio'], '.2f', 8)}{num(r['d'], '.3f', 8)}")
    return "\n".join(lines)
