"""The thesis's pendulum and knee-bend experiments: ``thesis-sip``, ``thesis-dip``, ``thesis-teo-squat``.

* ``thesis-sip`` (thesis §3.3.2.3 and §4.3, docs/sources.md#ankle-prototype): the ankle prototype, m = 10 kg, l = 1 m,
  g = 9.8, k = 0.1, a = 0.8; steps between +10 and -10 deg over 10 s. Thesis model-matching
  law vs the corrected computed-torque law vs PID vs LQR: tracking RMS and delay, figures.
* ``thesis-dip`` (thesis §5.3, docs/sources.md#double-pendulum): the double pendulum, m1 = 50, l1 = 1, m2 = 20,
  l2 = 0.2, k = 0.1; smooth references, ankle -27..-10 deg, hip -17..-10 deg, 8 s, dt = 0.002.
  The same four controllers, the open-loop eigenvalue check (±8.55, ±3.03 1/s) of the MuJoCo
  model's linearization against the A of thesis eq. 2.18, and LQR balance from a 5 deg tilt.
* ``thesis-teo-squat`` (thesis §6.4.1, Fig. 6.6): TEO bends its knees twice in 8 s under the ``squat`` controller.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...evaluate import evaluate
from ...registry import make_policy
from ..plots import plot_tracking_and_zmp, save_figure
from .results import write_results

CONTROLLERS = (
    ("model-matching (thesis, a = 0.8)", "model-matching", {"variant": "thesis", "a": 0.8}),
    ("model-matching (corrected)", "model-matching", {"variant": "corrected"}),
    ("PID", "pid", {}),
    ("LQR", "lqr", {}),
)


def tracking_delay(t: np.ndarray, reference: np.ndarray, obtained: np.ndarray, max_lag: float = 2.0) -> float:
    """Delay (s) maximizing the cross-correlation of the mean-removed signals, lags in [0, max_lag]."""
    dt = float(t[1] - t[0])
    r = reference - reference.mean()
    y = obtained - obtained.mean()
    best, best_lag = -np.inf, 0
    for lag in range(0, int(max_lag / dt) + 1):
        c = float(np.dot(r[: r.size - lag], y[lag:])) / max(1, r.size - lag)
        if c > best:
            best, best_lag = c, lag
    return best_lag * dt


def _run_controllers(env_id: str, env_kwargs: dict, joints: tuple, out: Path, progress: bool,
                     slug_prefix: str) -> tuple[dict[str, Any], list[str]]:
    import gymnasium as gym
    metrics: dict[str, Any] = {}
    rows = []
    env = gym.make(env_id, **env_kwargs)
    foot = env.unwrapped.task.spec.feet[0]
    env.close()
    for label, name, kwargs in CONTROLLERS:
        res = evaluate(env_id, lambda e, n=name, k=kwargs: make_policy(n, e, **k), episodes=1, seed=0,
                       env_kwargs=env_kwargs, progress=progress)
        trace = res["traces"][0].arrays()
        nj = len(joints)
        q = trace["obs"][:, :nj]
        ref = q - trace["tracking_error"]
        err = np.degrees(trace["tracking_error"])
        slug = f"{slug_prefix}_{name}_{kwargs.get('variant', '')}".rstrip("_")
        fig = plot_tracking_and_zmp(trace, joints, foot, out / f"{slug}.png", title=f"{env_id} — {label}")
        entry = {
            "tracking_rms_deg": {j: float(np.sqrt(np.mean(err[:, i] ** 2))) for i, j in enumerate(joints)},
            "tracking_max_deg": {j: float(np.max(np.abs(err[:, i]))) for i, j in enumerate(joints)},
            "delay_s": {j: tracking_delay(trace["t"], ref[:, i], q[:, i]) for i, j in enumerate(joints)},
            "zmp_margin_min_mm": float(1000 * trace["margin"].min()),
            "fell": bool(res["result"]["per_episode"][0]["fell"]),
            "figure": fig.name,
        }
        metrics[label] = entry
        rms = ", ".join(f"{entry['tracking_rms_deg'][j]:.3f}" for j in joints)
        mx = ", ".join(f"{entry['tracking_max_deg'][j]:.2f}" for j in joints)
        dl = ", ".join(f"{entry['delay_s'][j]:.3f}" for j in joints)
        rows.append(f"| {label} | {rms} | {mx} | {dl} | {entry['zmp_margin_min_mm']:.1f} | ![]({fig.name}) |")
    return metrics, rows


def thesis_sip(out: Path, progress: bool = True) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    env_id = "biped_envs/AnklePrototype-v0"
    env_kwargs = {"reference": "thesis_steps", "base": "fixed", "mass": 10.0, "length": 1.0, "gravity": 9.8,
                  "friction": 0.1}
    joints = ("ankle_pitch", "ankle_roll")
    metrics, rows = _run_controllers(env_id, env_kwargs, joints, out, progress, "sip")
    body = [
        "Thesis §3.3.2.3 / §4.3 (docs/sources.md#ankle-prototype): the ankle prototype as a 10 kg point mass at 1 m, "
        "g = 9.8, k = 0.1,",
        "a = 0.8; reference = steps between +10 and -10 deg over 10 s, seen through the motor model M(s)",
        "(critically damped, bandwidth from configs/envs/ankle_prototype.yaml: the identified model is not published).",
        "Both planes are tested; the roll schedule lags the pitch schedule by 1 s.",
        "",
        "| controller | RMS (deg) pitch, roll | max (deg) | delay (s) | min ZMP margin (mm) | figure |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "The thesis law closes the loop as ÿ + a y = a θr + θ̇r: undamped, so the error oscillates and never decays",
        "(docs/sources.md#model-matching) — its RMS is large and its delay long. The corrected computed-torque law",
        "(v = θ̈r + kd(θ̇r − ẏ) + kp(θr − y)) tracks the filtered steps closely. The clamped foot holds the rig: a",
        "negative ZMP margin means the ground reaction would leave the 0.245 × 0.14 m sole (a free foot would tip),",
        "which the ±10° test with a 10 kg mass at 1 m does whenever the pendulum leans back more than about 5°.",
    ]
    return write_results(out, "Reproduction: thesis single inverted pendulum (ankle prototype)", body,
                  {"experiment": "thesis-sip", "env": env_id, "env_kwargs": env_kwargs, "metrics": metrics})


def thesis_dip(out: Path, progress: bool = True) -> Path:
    from biped_envs.linearize import linearize
    from biped_envs.robots.dip import DIPParams, TORQUE_TO_GENERALIZED, build_dip_model, linear_model

    out.mkdir(parents=True, exist_ok=True)
    env_id = "biped_envs/DoublePendulum-v0"
    env_kwargs = {"reference": "thesis_smooth", "m1": 50.0, "l1": 1.0, "m2": 20.0, "l2": 0.2, "friction": 0.1,
                  "gravity": 9.8}
    joints = ("ankle", "hip")
    metrics, rows = _run_controllers(env_id, env_kwargs, joints, out, progress, "dip")
    # eigenvalue check: MuJoCo linearization (no damping, as eq. 2.18) in absolute coordinates vs the A of thesis
    # eq. 2.18
    params = DIPParams(friction=0.0)
    model = build_dip_model(params)
    a_rel, b_rel = linearize(model, np.zeros(2))
    # x_rel = [q1, q2, q1d, q2d] -> x_abs = [t1, t1d, t2, t2d]
    p = np.zeros((4, 4))
    p[0, 0] = p[1, 2] = 1.0
    p[2, 0] = p[2, 1] = 1.0
    p[3, 2] = p[3, 3] = 1.0
    a_abs = p @ a_rel @ np.linalg.inv(p)
    b_abs = p @ b_rel @ np.linalg.inv(TORQUE_TO_GENERALIZED)  # tau = G^-1 u
    a_spec, b_spec = linear_model(params)
    eig_mj = np.sort(np.linalg.eigvals(a_abs).real)
    eig_spec = np.sort(np.linalg.eigvals(a_spec).real)
    published = np.array([-8.55, -3.03, 3.03, 8.55])
    rel_err = float(np.max(np.abs(eig_mj - published) / published.__abs__()))
    a_err = float(np.max(np.abs(a_abs - a_spec)) / np.max(np.abs(a_spec)))
    b_err = float(np.max(np.abs(b_abs - b_spec)) / np.max(np.abs(b_spec)))
    # LQR balance from a 5 deg tilt (balance task, no pushes)
    bal = evaluate(env_id, lambda e: make_policy("lqr", e), episodes=10, seed=0,
                   env_kwargs={"task": "balance", "pushes": False}, progress=progress)
    bal_m = bal["result"]["metrics"]
    metrics["eigenvalues"] = {"mujoco": eig_mj.tolist(), "spec_matrix": eig_spec.tolist(),
                              "published": published.tolist(), "max_rel_error_vs_published": rel_err,
                              "A_rel_error": a_err, "B_rel_error": b_err}
    metrics["lqr_balance_5deg"] = {"fall_rate": bal_m["fall_rate"], "episodes": bal["result"]["episodes"],
                                   "zmp_margin_min_mm": bal_m["zmp_margin_min_mm"]}
    body = [
        "Thesis §5.3 (docs/sources.md#double-pendulum): m1 = 50 kg at l1 = 1 m, m2 = 20 kg at l2 = 0.2 m, k = 0.1, "
        "g = 9.8, dt = 0.002 s.",
        "References: the published curves are not given, so minimum-jerk transitions between set points in the",
        "thesis's ranges (ankle −27…−10°, hip −17…−10°) over 8 s (configs/envs/double_pendulum.yaml).",
        "",
        "| controller | RMS (deg) ankle, hip | max (deg) | delay (s) | min ZMP margin (mm) | figure |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "## Open-loop eigenvalues at upright",
        "",
        "MuJoCo model linearized (central differences, damping off as in eq. 2.18), mapped to absolute angles:",
        f"{np.round(eig_mj, 3).tolist()} 1/s; the A of thesis eq. 2.18: {np.round(eig_spec, 3).tolist()}; "
        "published ±8.55, ±3.03.",
        f"Max relative error vs published: {100 * rel_err:.2f} %; ‖A_mujoco − A_spec‖max / ‖A_spec‖max = {a_err:.2e};",
        f"same for B: {b_err:.2e}.",
        "",
        "## LQR balance",
        "",
        f"LQR on (A, B) from a uniform ±5° tilt of both links, 10 seeded episodes of 8 s: fall rate "
        f"{bal_m['fall_rate']:.2f}, min ZMP margin {bal_m['zmp_margin_min_mm']:.1f} mm.",
        "",
        "The thesis's ranges lean the 70 kg pendulum far behind the ankle (−27° at 1 m): the ZMP of the clamped",
        "foot leaves the sole for every controller — the test is only possible on a fixed base.",
    ]
    return write_results(out, "Reproduction: thesis double inverted pendulum (lower body)", body,
                  {"experiment": "thesis-dip", "env": env_id, "env_kwargs": env_kwargs, "metrics": metrics})


SQUAT_JOINT_PANELS = (("hip_pitch", "hip pitch"), ("knee", "knee"), ("ankle_pitch", "ankle pitch"),
                      ("hip_roll", "hip roll"), ("ankle_roll", "ankle roll"))


def _squat_episode(env_kwargs: dict, seed: int) -> dict[str, np.ndarray]:
    """One TEOSquat-v0 episode under the squat controller, stepped here: the time series of the figures."""
    import gymnasium as gym

    from biped_envs import physics

    env = gym.make("biped_envs/TEOSquat-v0", **env_kwargs)
    task = env.unwrapped.task
    policy = make_policy("squat", env)
    act_cols = [list(task.joints).index(name) for name in task.servo.joints]
    foot = task.spec.feet[0]
    obs, info = env.reset(seed=seed)
    rec: dict[str, list] = {k: [] for k in ("t", "q", "target", "h_ref", "com", "com_ref", "com_error", "zmp",
                                            "zmp_margin", "cp_margin", "soles", "reward")}
    state, start, steps, fell = None, np.ones(1, bool), 0, False
    while True:
        action, state = policy.predict(obs, state, start)
        start = np.zeros(1, bool)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        t = steps * task.dt
        target = np.empty(task.njoints)
        target[act_cols] = task.servo.target(env.unwrapped.core.state.prev_ctrl[0])  # the servo targets sent
        centres, yaw = task.sole_frames(env.unwrapped.core.sim.sensordata[:1])
        rec["t"].append(t)
        rec["q"].append(obs[task.obs_layout["q"]].copy())
        rec["target"].append(target)
        rec["h_ref"].append(obs[task.obs_layout["reference"]][0])
        rec["com"].append(np.asarray(info["com"]).copy())
        rec["com_ref"].append(np.asarray(info["com_reference"]).copy())
        rec["com_error"].append(np.asarray(info["com_error"]).copy())
        rec["zmp"].append(np.asarray(info["zmp"]).copy())
        rec["zmp_margin"].append(float(info["zmp_margin"]))
        rec["cp_margin"].append(float(info["capture_point_margin"]))
        rec["soles"].append(physics.sole_corners(centres[0, :, :2], yaw[0], foot.length, foot.width))
        rec["reward"].append(float(reward))
        if terminated or truncated:
            fell = bool(terminated)
            break
    out = {k: np.asarray(v) for k, v in rec.items()}
    out["fell"] = np.array(fell)
    out["joints"] = np.array(task.joints)
    out["depth"] = np.array(task.depth)
    out["max_depth"] = np.array(task.max_depth)
    out["h0"] = np.array(task.com_height0)
    out["times"] = task.squat.times
    out["transition"] = np.array(task.squat.transition)
    env.close()
    return out


def _squat_figures(ep: dict[str, np.ndarray], out: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = ep["t"]
    joints = list(ep["joints"])
    names = []
    # joint trajectories of both legs (thesis Fig. 6.6 layout: one panel per joint, right and left leg)
    fig, axes = plt.subplots(len(SQUAT_JOINT_PANELS), 2, figsize=(11, 11), sharex=True)
    for r, (kind, label) in enumerate(SQUAT_JOINT_PANELS):
        for c, side in enumerate(("right", "left")):
            j = joints.index(f"{side}_{kind}")
            ax = axes[r, c]
            ax.plot(t, np.degrees(ep["target"][:, j]), "k--", lw=1.0, label="servo target")
            ax.plot(t, np.degrees(ep["q"][:, j]), lw=1.4, label="measured (joint sensor)")
            ax.set_ylabel(f"{side} {label} (deg)")
            ax.grid(alpha=0.3)
            if r == 0:
                ax.set_title(f"{side} leg")
                ax.legend(loc="best", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("TEO knee bends: leg joint trajectories (cf. thesis Fig. 6.6)")
    save_figure(fig, out / "squat_joints.png", names, dpi=110)
    # CoM height: reference vs obtained, and the error
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    axes[0].plot(t, 1000 * ep["com_ref"][:, 2], "k--", lw=1.2, label="reference")
    axes[0].plot(t, 1000 * ep["com"][:, 2], lw=1.4, label="obtained")
    axes[0].set_ylabel("CoM height (mm)")
    axes[0].legend(loc="best", fontsize=8)
    axes[1].plot(t, 1000 * ep["com_error"][:, 2], label="height")
    axes[1].plot(t, 1000 * ep["com_error"][:, 0], label="x")
    axes[1].plot(t, 1000 * ep["com_error"][:, 1], label="y")
    axes[1].set_ylabel("CoM error (mm)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("CoM height reference vs obtained")
    save_figure(fig, out / "squat_com.png", names, dpi=110)
    # ZMP against the support polygon: x-y, and x / y over time
    fig = plt.figure(figsize=(12, 6))
    ax = fig.add_subplot(1, 2, 1)
    soles = 1000 * ep["soles"][0]
    for k, corners in enumerate(soles):
        poly = np.vstack([corners, corners[:1]])
        ax.plot(poly[:, 0], poly[:, 1], color="tab:green", lw=1.5, label="soles" if k == 0 else None)
    hull = np.vstack([soles[0][[0, 1]], soles[1][[2, 3]], soles[0][[0]]])
    ax.plot(hull[:, 0], hull[:, 1], color="tab:green", lw=0.8, ls=":", label="support polygon")
    zmp = 1000 * ep["zmp"]
    ax.plot(zmp[:, 0], zmp[:, 1], color="tab:red", lw=1.0, label="ZMP")
    ax.plot(1000 * ep["com"][:, 0], 1000 * ep["com"][:, 1], color="tab:blue", lw=1.0, label="CoM (ground projection)")
    ax.plot(1000 * ep["com_ref"][0, 0], 1000 * ep["com_ref"][0, 1], "k+", ms=10, label="CoM target")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("ZMP path in the support polygon")
    xlo, xhi = soles[..., 0].min(), soles[..., 0].max()
    ylo, yhi = soles[..., 1].min(), soles[..., 1].max()
    for i, (axis, lo, hi) in enumerate((("x", xlo, xhi), ("y", ylo, yhi))):
        a = fig.add_subplot(2, 2, 2 * (i + 1))
        a.plot(t, zmp[:, i], color="tab:red", label=f"ZMP {axis}")
        a.plot(t, 1000 * ep["com"][:, i], color="tab:blue", lw=0.8, label=f"CoM {axis}")
        a.axhspan(lo, hi, color="tab:green", alpha=0.12, label="support polygon")
        a.set_ylabel(f"{axis} (mm)")
        a.grid(alpha=0.3)
        a.legend(loc="best", fontsize=8)
        if i == 1:
            a.set_xlabel("time (s)")
    save_figure(fig, out / "squat_zmp.png", names, dpi=110)
    return names


def thesis_teo_squat(out: Path, progress: bool = True) -> Path:
    """TEO bends its knees twice in 8 s (thesis §6.4.1, Fig. 6.6) under the ``squat`` controller."""
    out.mkdir(parents=True, exist_ok=True)
    env_id = "biped_envs/TEOSquat-v0"
    env_kwargs: dict[str, Any] = {}
    ep = _squat_episode(env_kwargs, seed=0)
    figures = _squat_figures(ep, out)
    err = ep["com_error"]
    joints = list(ep["joints"])
    q = np.degrees(ep["q"])
    ranges = {j: {"min_deg": float(q[:, i].min()), "max_deg": float(q[:, i].max()),
                  "range_deg": float(np.ptp(q[:, i]))} for i, j in enumerate(joints)}
    depth = float(ep["depth"])
    metrics: dict[str, Any] = {
        "com_rms_mm": float(1000 * np.sqrt(np.mean(err[:, 2] ** 2))),
        "com_max_mm": float(1000 * np.max(np.abs(err[:, 2]))),
        "com_xy_rms_mm": [float(v) for v in 1000 * np.sqrt(np.mean(err[:, :2] ** 2, axis=0))],
        "com_xy_max_mm": [float(v) for v in 1000 * np.max(np.abs(err[:, :2]), axis=0)],
        "com_depth_reached_mm": float(1000 * (ep["com"][0, 2] - ep["com"][:, 2].min())),
        "zmp_margin_min_mm": float(1000 * ep["zmp_margin"].min()),
        "zmp_margin_p5_mm": float(1000 * np.percentile(ep["zmp_margin"], 5)),
        "capture_point_margin_min_mm": float(1000 * ep["cp_margin"].min()),
        "fell": bool(ep["fell"]),
        "episode_seconds": float(ep["t"][-1]),
        "return": float(ep["reward"].sum()),
        "depth_m": depth,
        "max_depth_m": float(ep["max_depth"]),
        "joint_ranges_deg": ranges,
    }
    # the same controller over 8 seeded episodes (reset noise), native vector env
    res = evaluate(env_id, lambda e: make_policy("squat", e), episodes=8, seed=0, num_envs=8,
                   env_kwargs=env_kwargs, progress=progress)
    seeds_m = res["result"]["metrics"]
    metrics["seeds_0_7"] = {"fall_rate": seeds_m["fall_rate"], "zmp_margin_min_mm": seeds_m["zmp_margin_min_mm"],
                            "zmp_margin_p5_mm": seeds_m["zmp_margin_p5_mm"], "return_mean": seeds_m["return_mean"]}
    m = metrics
    times = ", ".join(f"{v:.2f}" for v in ep["times"])
    jrows = [f"| {j} | {r['min_deg']:.1f} | {r['max_deg']:.1f} | {r['range_deg']:.1f} |" for j, r in ranges.items()]
    body = [
        "Thesis §6.4.1: \"the robot bends its knees twice. The simulation time, in this case, is",
        "8 seconds\" (joint curves only in Fig. 6.6, no numbers). Here the bend is defined by the CoM: its height",
        f"goes down by {1000 * depth:.0f} mm and back up twice in minimum-jerk transitions of "
        f"{float(ep['transition']):.1f} s starting at {times} s,",
        "x, y held over the mid-point of the ankle axes (configs/envs/teo_squat.yaml). The controller (policy `squat`,",
        "configs/controllers/squat.yaml): whole-body IK table (pelvis position putting the model's CoM on the",
        "reference, soles fixed) -> analytic leg IK -> servo targets with the servo-lag feed-forward, slow",
        "integrals of the measured CoM error and of the joint errors, capture-point feedback through the ankles.",
        "",
        f"Depth limit: the IK pose keeps every leg joint 1 deg inside its soft range down to "
        f"{1000 * m['max_depth_m']:.1f} mm; the ankle pitch",
        "(soft limit −23.1°) is the limiting joint — deeper bends are rejected at construction.",
        "",
        "| metric | value |",
        "|---|---|",
        f"| CoM height tracking RMS / max (mm) | {m['com_rms_mm']:.2f} / {m['com_max_mm']:.2f} |",
        f"| CoM x, y RMS (mm) | {m['com_xy_rms_mm'][0]:.2f}, {m['com_xy_rms_mm'][1]:.2f} |",
        f"| CoM x, y max (mm; the first includes the reset's offset) | {m['com_xy_max_mm'][0]:.2f}, "
        f"{m['com_xy_max_mm'][1]:.2f} |",
        f"| CoM depth reached (mm) | {m['com_depth_reached_mm']:.1f} (reference {1000 * depth:.0f}) |",
        f"| min / 5th-percentile ZMP margin (mm) | {m['zmp_margin_min_mm']:.1f} / {m['zmp_margin_p5_mm']:.1f} |",
        f"| min capture-point margin (mm) | {m['capture_point_margin_min_mm']:.1f} |",
        f"| fell | {m['fell']} |",
        f"| 8 seeds: fall rate, min ZMP margin (mm) | {m['seeds_0_7']['fall_rate']:.2f}, "
        f"{m['seeds_0_7']['zmp_margin_min_mm']:.1f} |",
        "",
        "| joint | min (deg) | max (deg) | range (deg) |",
        "|---|---|---|---|",
        *jrows,
        "",
        *[f"![]({f})" for f in figures],
        "",
        "The thesis's figure compares OpenHRP3 with the real robot's encoders; here the comparison is the servo",
        "target against the simulated joint sensor. The thesis does not give the bend depth: with the CoM held",
        "over the feet, TEO's ankle-pitch range allows only about 3 cm of CoM travel in this model.",
    ]
    return write_results(out, "Reproduction: TEO knee bends (thesis §6.4.1, Fig. 6.6)", body,
                  {"experiment": "thesis-teo-squat", "env": env_id, "env_kwargs": env_kwargs, "seed": 0,
                   "metrics": metrics, "figures": figures})

