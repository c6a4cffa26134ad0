"""``biped reproduce NAME --out DIR``: rerun the source documents' experiments.

* ``thesis-sip`` (thesis §3.3.2.3 and §4.3, SPEC §2): the ankle prototype, m = 10 kg, l = 1 m,
  g = 9.8, k = 0.1, a = 0.8; steps between +10 and -10 deg over 10 s. Thesis model-matching
  law vs the corrected computed-torque law vs PID vs LQR: tracking RMS and delay, figures.
* ``thesis-dip`` (thesis §5.3, SPEC §3): the double pendulum, m1 = 50, l1 = 1, m2 = 20,
  l2 = 0.2, k = 0.1; smooth references, ankle -27..-10 deg, hip -17..-10 deg, 8 s, dt = 0.002.
  The same four controllers, the open-loop eigenvalue check (±8.55, ±3.03 1/s) of the MuJoCo
  model's linearization against SPEC §3's A, and LQR balance from a 5 deg tilt.

Each writes ``DIR/report.md``, ``DIR/results.json`` (with a ``metrics`` object) and figures.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .evaluate import evaluate, versions
from .plots import plot_tracking_and_zmp
from .policy import make_policy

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


def _write(out: Path, title: str, body: list[str], results: dict[str, Any]) -> Path:
    results["versions"] = versions()
    (out / "results.json").write_text(json.dumps(results, indent=2))
    report = out / "report.md"
    report.write_text("\n".join([f"# {title}", ""] + body + ["", f"Versions: {results['versions']}", ""]))
    return report


def thesis_sip(out: Path, progress: bool = True) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    env_id = "biped_envs/AnklePrototype-v0"
    env_kwargs = {"reference": "thesis_steps", "base": "fixed", "mass": 10.0, "length": 1.0, "gravity": 9.8,
                  "friction": 0.1}
    joints = ("ankle_pitch", "ankle_roll")
    metrics, rows = _run_controllers(env_id, env_kwargs, joints, out, progress, "sip")
    body = [
        "Thesis §3.3.2.3 / §4.3 (SPEC §2): the ankle prototype as a 10 kg point mass at 1 m, g = 9.8, k = 0.1,",
        "a = 0.8; reference = steps between +10 and -10 deg over 10 s, seen through the motor model M(s)",
        "(critically damped, bandwidth from configs/envs/ankle_prototype.yaml: the identified model is not published).",
        "Both planes are tested; the roll schedule lags the pitch schedule by 1 s.",
        "",
        "| controller | RMS (deg) pitch, roll | max (deg) | delay (s) | min ZMP margin (mm) | figure |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "The thesis law closes the loop as ÿ + a y = a θr + θ̇r: undamped, so the error oscillates and never decays",
        "(SPEC §2's known flaw) — its RMS is large and its delay long. The corrected computed-torque law",
        "(v = θ̈r + kd(θ̇r − ẏ) + kp(θr − y)) tracks the filtered steps closely. The clamped foot holds the rig: a",
        "negative ZMP margin means the ground reaction would leave the 0.245 × 0.14 m sole (a free foot would tip),",
        "which the ±10° test with a 10 kg mass at 1 m does whenever the pendulum leans back more than about 5°.",
    ]
    return _write(out, "Reproduction: thesis single inverted pendulum (ankle prototype)", body,
                  {"experiment": "thesis-sip", "env": env_id, "env_kwargs": env_kwargs, "metrics": metrics})


def thesis_dip(out: Path, progress: bool = True) -> Path:
    import gymnasium as gym

    from biped_envs.linearize import linearize
    from biped_envs.robots.dip import DIPParams, JOINT_TO_ABSOLUTE, TORQUE_TO_GENERALIZED, build_dip_model, linear_model

    out.mkdir(parents=True, exist_ok=True)
    env_id = "biped_envs/DoublePendulum-v0"
    env_kwargs = {"reference": "thesis_smooth", "m1": 50.0, "l1": 1.0, "m2": 20.0, "l2": 0.2, "friction": 0.1,
                  "gravity": 9.8}
    joints = ("ankle", "hip")
    metrics, rows = _run_controllers(env_id, env_kwargs, joints, out, progress, "dip")
    # eigenvalue check: MuJoCo linearization (no damping, as eq. 2.18) in absolute coordinates vs SPEC's A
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
    metrics["eigenvalues"] = {"mujoco": eig_mj.tolist(), "spec_matrix": eig_spec.tolist(), "published": published.tolist(),
                              "max_rel_error_vs_published": rel_err, "A_rel_error": a_err, "B_rel_error": b_err}
    metrics["lqr_balance_5deg"] = {"fall_rate": bal_m["fall_rate"], "episodes": bal["result"]["episodes"],
                                   "zmp_margin_min_mm": bal_m["zmp_margin_min_mm"]}
    body = [
        "Thesis §5.3 (SPEC §3): m1 = 50 kg at l1 = 1 m, m2 = 20 kg at l2 = 0.2 m, k = 0.1, g = 9.8, dt = 0.002 s.",
        "References: the published curves are not given, so minimum-jerk transitions between set points in the",
        "thesis's ranges (ankle −27…−10°, hip −17…−10°) over 8 s (configs/envs/double_pendulum.yaml).",
        "",
        "| controller | RMS (deg) ankle, hip | max (deg) | delay (s) | min ZMP margin (mm) | figure |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        "## Open-loop eigenvalues at upright",
        "",
        f"MuJoCo model linearized (central differences, damping off as in eq. 2.18), mapped to absolute angles:",
        f"{np.round(eig_mj, 3).tolist()} 1/s; SPEC §3's A: {np.round(eig_spec, 3).tolist()}; published ±8.55, ±3.03.",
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
    return _write(out, "Reproduction: thesis double inverted pendulum (lower body)", body,
                  {"experiment": "thesis-dip", "env": env_id, "env_kwargs": env_kwargs, "metrics": metrics})


EXPERIMENTS: dict[str, tuple[Callable[..., Path], str]] = {
    "thesis-sip": (thesis_sip, "ankle prototype, ±10° steps, model matching vs corrected vs PID vs LQR"),
    "thesis-dip": (thesis_dip, "double pendulum, smooth references, controllers + eigenvalue check"),
}
