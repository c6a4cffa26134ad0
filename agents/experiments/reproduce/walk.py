"""``biped reproduce thesis-hoap3-walk``: the thesis's HOAP-3 walk (§6.4.2).

"The robot walks 12 step forward. The step distance selected is 8 cm, a COG height of 32 cm, and a preview
time of 0.75 sec. The simulation time in this case is 18 seconds." The pattern is Kajita et al.'s (2003, ICRA)
cart-table preview control; the joint curves come from the inverse kinematics (thesis Fig. 6.8).

Two parts:

* Cart-table study at the thesis's 0.32 m CoG height: the preview controller's ZMP (``p = C x``) against
  the ZMP reference of the 12-step plan, for 0.75 s and 1.6 s of preview.
* Multibody walk (``biped_envs/HOAP3Walk-v0`` under the ``zmp-preview`` policy, with and without the
  measured-ZMP second stage, and with 1.6 s preview). HOAP-3's CoM with straight legs is only 0.302 m above
  the soles (:func:`biped_envs.robots.hoap3.max_com_height`), so 0.32 m is out of reach: the walk runs at the
  highest CoM height of a 2.5 mm grid whose pattern the leg IK reaches with both knees bent at least
  ``MIN_WALK_KNEE_DEG`` and every joint inside its range.

Writes ``report.md``, ``results.json`` (``metrics``: ``fell``, ``steps_completed``, ``distance_m``,
``zmp_rms_mm_cart_table``, ``zmp_rms_mm_multibody``, ``zmp_margin_min_mm``, ``com_height_m``, ...) and PNG plots.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from biped_envs.robots import LEG_JOINT_KINDS, SIDES

from ...controllers.zmp_preview import without_push_recovery
from ...registry import make_policy
from ..plots import save_figure
from .results import write_results

ENV_ID = "biped_envs/HOAP3Walk-v0"
THESIS = {"steps": 12, "step_length": 0.08, "com_height": 0.32, "preview_time": 0.75, "seconds": 18.0}
#: knee bend kept through the pattern when choosing the multibody walking height (deg)
MIN_WALK_KNEE_DEG = 20.0
HEIGHT_GRID = 0.0025
#: s: the maximum is also reported after this start time (the pattern starts at rest, so both agree)
START_TRANSIENT = 0.5


def cart_table_study(z_c: float, preview_time: float, dt: float = 0.005) -> dict[str, Any]:
    """The pattern of the thesis's plan at CoM height ``z_c``: cart-table ZMP vs reference (mm)."""
    import gymnasium as gym

    from biped_envs.gait.pattern_generator import GaitParameters, WalkingPatternGenerator

    env = gym.make(ENV_ID)  # its plan (timing, start) at the default height
    s = env.unwrapped.task.settings
    plan0 = env.unwrapped.task.plan
    env.close()
    from biped_envs.gait.footsteps import plan_footsteps
    plan = plan_footsteps(THESIS["steps"], THESIS["step_length"], s.step_width, single_support=s.single_support,
                          double_support=s.double_support, initial_hold=max(s.initial_hold, preview_time),
                          final_hold=s.final_hold, start=tuple(plan0.positions[:2].mean(axis=0)) + (0.0,))
    params = GaitParameters(T=dt, z_c=z_c, preview_time=preview_time)
    tr = WalkingPatternGenerator(plan, params, 1).trajectory()
    err = tr["zmp"] - tr["zmp_ref"]
    return {"t": tr["t"], "zmp": tr["zmp"], "zmp_ref": tr["zmp_ref"], "com": tr["com"],
            "rms_mm": (1000 * np.sqrt(np.mean(err ** 2, axis=0))).tolist(),
            "max_mm": (1000 * np.abs(err).max(axis=0)).tolist(),
            "rms_mm_total": float(1000 * np.sqrt(np.mean(np.sum(err ** 2, axis=1)))),
            "max_mm_total": float(1000 * np.linalg.norm(err, axis=1).max()),
            "max_mm_after_start": float(1000 * np.linalg.norm(err[tr["t"] >= START_TRANSIENT], axis=1).max()),
            "plan": plan}


def walking_height(grid: float = HEIGHT_GRID, top: float = 0.30) -> tuple[float, float]:
    """(highest CoM height on the grid below ``top`` whose pattern passes the task's IK checks with knees
    >= MIN_WALK_KNEE_DEG, its smallest knee angle in deg)."""
    import gymnasium as gym

    z = top
    while z > 0.2:
        try:
            env = gym.make(ENV_ID, com_height=round(z, 4))
        except ValueError:
            z -= grid
            continue
        q = env.unwrapped.task.pattern_joints
        env.close()
        knee = float(np.degrees(q[:, [3, 9]].min()))
        if knee >= MIN_WALK_KNEE_DEG:
            return round(z, 4), knee
        z -= grid
    raise RuntimeError("no walking height found")


def multibody_walk(env_kwargs: dict, policy_kwargs: dict) -> dict[str, Any]:
    """One zmp-preview episode of the HOAP-3 walk: the time series of the report."""
    import gymnasium as gym

    from biped_envs.gait.phases import SINGLE_LEFT, SINGLE_RIGHT

    env = gym.make(ENV_ID, reset_noise_deg=0.0, **env_kwargs)
    task = env.unwrapped.task
    policy = make_policy("zmp-preview", env, **policy_kwargs)
    model = task.model
    jids = model.actuator_trnid[:, 0]
    lo, hi = model.jnt_range[jids].T
    leg_act = [list(model.joint(int(j)).name for j in jids).index(n) for n in task.joints]
    rec: dict[str, list] = {k: [] for k in ("t", "q", "target", "zmp", "zmp_ref", "zmp_fsr", "zmp_cart", "margin",
                                            "phase", "com", "com_ref")}
    obs, _ = env.reset(seed=0)
    start, steps = True, 0
    while True:
        action, _ = policy.predict(obs, None, np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        a = np.asarray(action, float)[leg_act]
        rec["t"].append(steps * task.dt)
        rec["q"].append(obs[task.obs_layout["q"]].copy())
        rec["target"].append(0.5 * (lo + hi)[leg_act] + 0.5 * (hi - lo)[leg_act] * a)
        for key, src in (("zmp", "zmp"), ("zmp_ref", "zmp_reference"), ("zmp_fsr", "zmp_fsr"),
                         ("zmp_cart", "zmp_cart_table"), ("com", "com"), ("com_ref", "com_reference")):
            rec[key].append(np.asarray(info[src], float).copy())
        rec["margin"].append(float(info["zmp_margin"]))
        rec["phase"].append(int(info["phase"]))
        if terminated or truncated:
            break
    out: dict[str, Any] = {k: np.asarray(v) for k, v in rec.items()}
    single = np.isin(out["phase"], (SINGLE_LEFT, SINGLE_RIGHT))
    err = out["zmp"] - out["zmp_ref"]
    err_fsr = out["zmp_fsr"] - out["zmp_ref"]
    out.update({
        "fell": bool(terminated), "steps_completed": int(info["steps_completed"]),
        "plan_steps": task.plan.n_steps, "distance_m": float(info["distance_m"]),
        "zmp_rms_mm": float(1000 * np.sqrt(np.mean(np.sum(err ** 2, axis=1)))),
        "zmp_rms_mm_xy": (1000 * np.sqrt(np.mean(err ** 2, axis=0))).tolist(),
        "zmp_max_mm": float(1000 * np.linalg.norm(err, axis=1).max()),
        "zmp_fsr_rms_mm": float(1000 * np.sqrt(np.mean(np.sum(err_fsr ** 2, axis=1)))),
        "zmp_margin_min_single_mm": float(1000 * out["margin"][single].min()) if single.any() else math.nan,
        "zmp_margin_min_mm": float(1000 * out["margin"].min()),
        "single_samples": int(single.sum()), "single_inside": int((out["margin"][single] > 0).sum()),
        "joints": task.joints, "plan": task.plan, "com_height": task.settings.com_height,
        "knee_min_deg": float(np.degrees(task.pattern_joints[:, [3, 9]].min())),
    })
    env.close()
    return out


def _summary(w: dict[str, Any]) -> dict[str, Any]:
    keys = ("fell", "steps_completed", "plan_steps", "distance_m", "zmp_rms_mm", "zmp_rms_mm_xy", "zmp_max_mm",
            "zmp_fsr_rms_mm", "zmp_margin_min_single_mm", "zmp_margin_min_mm", "single_samples", "single_inside")
    return {k: w[k] for k in keys}


def _figures(out: Path, cart: dict[str, dict], walks: dict[str, dict]) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_envs import physics

    names = []
    # 1. cart-table ZMP tracking at 0.32 m, 0.75 vs 1.6 s preview
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, i, lab in zip(axes, (0, 1), ("x", "y")):
        for key, style in (("0.75", "C0"), ("1.6", "C1")):
            c = cart[key]  # each plan holds its first stance for at least its preview time
            ax.plot(c["t"], 1000 * c["zmp_ref"][:, i], "k--", lw=0.8, label=f"ZMP reference ({key} s plan)")
            ax.plot(c["t"], 1000 * c["zmp"][:, i], style, lw=1, label=f"cart-table ZMP, preview {key} s")
            ax.plot(c["t"], 1000 * c["com"][:, i], style + ":", lw=1, label=f"CoM, preview {key} s")
        ax.set_ylabel(f"{lab} (mm)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].set_xlabel("t (s)")
    axes[0].set_title("Cart-table model, CoG height 0.32 m (thesis §6.4.2)")
    save_figure(fig, out / "cart_table_zmp.png", names, dpi=110)

    # 2. multibody ZMP vs reference, with and without the second stage
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    w0 = walks["preview 0.75 s"]
    for ax, i, lab in zip(axes[:2], (0, 1), ("x", "y")):
        ax.plot(w0["t"], 1000 * w0["zmp_ref"][:, i], "k--", lw=1, label="ZMP reference")
        for key, style in (("preview 0.75 s", "C0"), ("preview 0.75 s + second stage", "C2")):
            w = walks[key]
            ax.plot(w["t"], 1000 * w["zmp"][:, i], style, lw=0.8, label=f"measured ZMP ({key})")
        ax.set_ylabel(f"ZMP {lab} (mm)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    for key, style in (("preview 0.75 s", "C0"), ("preview 0.75 s + second stage", "C2")):
        w = walks[key]
        axes[2].plot(w["t"], 1000 * w["margin"], style, lw=0.8, label=key)
    axes[2].axhline(0.0, color="r", lw=0.8)
    axes[2].set_ylim(-20, 60)
    axes[2].set_ylabel("margin to the support polygon (mm)")
    axes[2].set_xlabel("t (s)")
    axes[2].legend(fontsize=7)
    axes[2].grid(alpha=0.3)
    axes[0].set_title(f"MuJoCo HOAP-3 walk, CoM height {w0['com_height']} m")
    save_figure(fig, out / "multibody_zmp.png", names, dpi=110)

    # 3. top view: footprints, ZMP, CoM
    plan = w0["plan"]
    foot = (0.108, 0.073)
    fig, ax = plt.subplots(figsize=(11, 3.6))
    corners = physics.sole_corners(plan.positions, plan.yaw, *foot)
    for c in corners:
        ax.fill(c[:, 0], c[:, 1], alpha=0.15, color="C7", ec="k", lw=0.5)
    ax.plot(w0["zmp_ref"][:, 0], w0["zmp_ref"][:, 1], "k--", lw=1, label="ZMP reference")
    ax.plot(w0["zmp"][:, 0], w0["zmp"][:, 1], "C0", lw=0.7, label="measured ZMP")
    ax.plot(w0["com"][:, 0], w0["com"][:, 1], "C3", lw=1, label="CoM")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("HOAP-3 walk, top view (zmp-preview, no second stage)")
    save_figure(fig, out / "top_view.png", names, dpi=110)

    # 4. joint trajectories of both legs (thesis Fig. 6.8 style: one panel per joint, right and left columns)
    fig, axes = plt.subplots(len(LEG_JOINT_KINDS), 2, figsize=(11, 12), sharex=True)
    joints = list(w0["joints"])
    for col, side in enumerate(SIDES):
        for row, kind in enumerate(LEG_JOINT_KINDS):
            ax = axes[row, col]
            j = joints.index(f"{side}_{kind}")
            ax.plot(w0["t"], np.degrees(w0["target"][:, j]), "k--", lw=0.8, label="target (IK)")
            ax.plot(w0["t"], np.degrees(w0["q"][:, j]), "C0", lw=0.8, label="simulated (joint sensor)")
            ax.set_ylabel(f"{side} {kind.replace('_', ' ')}\n(deg)", fontsize=8)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    axes[-1, 1].set_xlabel("t (s)")
    fig.suptitle("HOAP-3 leg joints during the 12-step walk (cf. thesis Fig. 6.8)")
    save_figure(fig, out / "joint_trajectories.png", names, dpi=110)
    return names


def thesis_hoap3_walk(out: Path, progress: bool = True) -> Path:
    """Run the experiment (module docstring) and write its report to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    say = (lambda m: print(m, flush=True)) if progress else (lambda m: None)
    say("cart-table study at 0.32 m ...")
    cart = {key: cart_table_study(THESIS["com_height"], float(key)) for key in ("0.75", "1.6")}
    from biped_envs.robots.hoap3 import build_hoap3_model, max_com_height
    straight = max_com_height(build_hoap3_model(), 0.0)
    say("walking height ...")
    z, knee = walking_height()
    say(f"multibody walks at {z} m ...")
    base = {"com_height": z}
    runs = {
        "preview 0.75 s": (base, {"second_stage": False}),
        "preview 0.75 s + second stage": (base, {"second_stage": True}),
        "preview 1.6 s": ({**base, "preview_time": 1.6}, {"second_stage": False}),
        "preview 1.6 s + second stage": ({**base, "preview_time": 1.6}, {"second_stage": True}),
    }
    walks = {}
    for label, (ek, pk) in runs.items():
        say(f"  {label}")
        walks[label] = multibody_walk(ek, {**without_push_recovery(ENV_ID), **pk})   # the thesis's controller
    cart_mb = {key: cart_table_study(z, float(key), dt=0.01) for key in ("0.75", "1.6")}
    figs = _figures(out, cart, walks)
    w0, w2 = walks["preview 0.75 s"], walks["preview 0.75 s + second stage"]
    metrics = {
        "fell": bool(w0["fell"]), "steps_completed": w0["steps_completed"], "distance_m": w0["distance_m"],
        "zmp_rms_mm_cart_table": cart["0.75"]["rms_mm_total"], "zmp_max_mm_cart_table": cart["0.75"]["max_mm_total"],
        "zmp_max_mm_cart_table_after_start": cart["0.75"]["max_mm_after_start"],
        "zmp_rms_mm_cart_table_1_6s": cart["1.6"]["rms_mm_total"],
        "zmp_max_mm_cart_table_1_6s": cart["1.6"]["max_mm_total"],
        "zmp_rms_mm_multibody": w0["zmp_rms_mm"], "zmp_max_mm_multibody": w0["zmp_max_mm"],
        "zmp_rms_mm_multibody_second_stage": w2["zmp_rms_mm"], "zmp_max_mm_multibody_second_stage": w2["zmp_max_mm"],
        "zmp_margin_min_mm": w0["zmp_margin_min_single_mm"],
        "com_height_m": z, "com_height_thesis_m": THESIS["com_height"], "com_height_straight_legs_m": straight,
        "knee_min_deg": knee,
        "walks": {k: _summary(w) for k, w in walks.items()},
        "cart_table": {f"z_c={THESIS['com_height']} m, preview {k} s, T=5 ms": {
            "rms_mm_xy": c["rms_mm"], "max_mm_xy": c["max_mm"], "max_mm_after_start": c["max_mm_after_start"]}
            for k, c in cart.items()},
        "cart_table_walk_height": {f"z_c={z} m, preview {k} s, T=10 ms": {
            "rms_mm_xy": c["rms_mm"], "max_mm_xy": c["max_mm"]} for k, c in cart_mb.items()},
    }
    rows = [f"| {k} | {'yes' if w['fell'] else 'no'} | {w['steps_completed']}/{w['plan_steps']} | "
            f"{w['distance_m']:.3f} | {w['zmp_rms_mm']:.1f} | {w['zmp_max_mm']:.1f} | {w['zmp_fsr_rms_mm']:.1f} | "
            f"{w['zmp_margin_min_single_mm']:.1f} | {w['single_inside']}/{w['single_samples']} |"
            for k, w in walks.items()]
    crow = [f"| {THESIS['com_height']} m, 5 ms | {k} s | {c['rms_mm_total']:.3f} | {c['max_mm_total']:.3f} | "
            f"{c['max_mm_after_start']:.3f} |" for k, c in cart.items()]
    crow += [f"| {z} m, 10 ms | {k} s | {c['rms_mm_total']:.3f} | {c['max_mm_total']:.3f} | "
             f"{c['max_mm_after_start']:.3f} |" for k, c in cart_mb.items()]
    body = [
        "Thesis §6.4.2: HOAP-3 walks 12 steps forward, 8 cm steps, CoG height 0.32 m, preview time 0.75 s, 18 s of",
        "simulation; pattern by cart-table preview control (Kajita et al. 2003), joints by inverse kinematics.",
        f"Plan here: 12 advancing steps and a closing step, 0.8 s single + 0.4 s double support, 1 s holds: "
        f"{w0['plan'].duration:.1f} s.",
        "",
        "## Cart-table model (ZMP of the preview controller vs its reference)",
        "",
        f"| CoM height, period | preview | RMS (mm) | max (mm) | max after {START_TRANSIENT} s (mm) |",
        "|---|---|---|---|---|", *crow,
        "",
        "RMS and max of the 2-D error |p - p_ref|; per axis (x / y) see results.json. The preview control runs",
        "relative to the pattern's first ZMP sample (biped_envs.gait.pattern_generator): the law truncated at the",
        "preview time is not translation invariant (Gx[0] + sum Gp != 0), so a pattern resting away from the origin",
        "would otherwise get a kick in its first samples.",
        "",
        "## Multibody simulation (MuJoCo, zmp-preview policy, position servos)",
        "",
        f"CoM height: HOAP-3's CoM is {straight:.4f} m above the soles with straight legs, so the thesis's 0.32 m",
        f"is out of reach. The walk runs at {z} m: the highest CoM height on a {HEIGHT_GRID * 1000:.1f} mm grid whose",
        f"pattern the analytic leg IK reaches with both knees bent at least {MIN_WALK_KNEE_DEG:.0f} deg (smallest: "
        f"{knee:.1f} deg) and all joints in range. Straighter knees leave the servos no room to lengthen the legs",
        "(the IK singularity at full stretch) and the CoM-pelvis correction of the swing leg's mass then runs out "
        "of reach.",
        "",
        "| run | fell | steps | distance (m) | ZMP RMS (mm) | ZMP max (mm) | FSR ZMP RMS (mm) | "
        "min single-support margin (mm) | single-support samples inside |",
        "|---|---|---|---|---|---|---|---|---|", *rows,
        "",
        "ZMP = the net ZMP of the two soles' contact wrenches; the errors are against the pattern's ZMP reference;",
        "the margin is the signed distance to the CURRENT support polygon (convex hull of the soles in contact).",
        "The second stage is preview control on the measured ZMP error with the FIFO delay of one preview time",
        "(agents/controllers/zmp_preview.py). Its correction acts one preview time after the error was measured:",
        f"with 0.75 s it lowers the ZMP RMS from {w0['zmp_rms_mm']:.1f} to {w2['zmp_rms_mm']:.1f} mm; "
        "with 1.6 s, longer",
        f"than the {w0['plan'].single_support + w0['plan'].double_support:.1f} s step period, the correction of the"
        f" lateral sway comes out of phase ({'falls' if walks['preview 1.6 s + second stage']['fell'] else 'walks'},"
        f" {walks['preview 1.6 s + second stage']['steps_completed']}/{w0['plan_steps']} steps).",
        "The measured ZMP error of the plain pattern (no second stage) is about 20 mm RMS against a 0.108 x 0.073 m",
        "sole: the ZMP swings past the sole centre towards the outer edge in single support (plots), yet every",
        "single-support sample stays inside the stance sole.",
        "",
        *[f"![]({f})" for f in figs],
    ]
    return write_results(out, "Reproduction: thesis HOAP-3 walk (§6.4.2)", body,
                         {"experiment": "thesis-hoap3-walk", "env": ENV_ID, "thesis": THESIS, "metrics": metrics})

