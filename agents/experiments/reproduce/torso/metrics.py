"""The paper-torso numbers from the experiment's walks: the compared samples, every wrench comparison's
relative RMS error per paper-axes component (one table, :func:`wrench_errors`), the couplings, the lower-body
table, the mechanisms' reproduction table, the results' ``metrics`` and the targets.

Relative RMS error of a component: RMS(model - target) over the compared samples / the range of the target
(:func:`rel_rms`); paper axes throughout (x walking, y vertical, z lateral, :mod:`biped_envs.torso_wrench`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .dynamics import instant_base_wrench, moving_base_wrench, transfer_qpos, transfer_state
from .emulator import EmulatorDesign, released_at_start, scaled_mechanisms
from .runs import UNSATURATED_TORQUE_SCALE, Walks

#: paper-axes component names (the report's columns)
PAPER_NAMES: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: the RPPP's GSE inputs (the paper's section 4.3) and the components its couplings carry
INPUTS: tuple[str, ...] = ("Fx", "Fy", "Fz", "My")
COUPLED: tuple[str, ...] = ("Mx", "Mz")
TARGET_REL_RMS = 0.10
#: samples before this time (s) are left out of every wrench comparison: the reset's settling, while the servos
#: pick up the robot's weight from their unloaded start (the report gives each component's range with and without)
SETTLE_S = 0.25
#: half-width (s) of the windows around touch-downs left out by the impact-excluded comparison
IMPACT_WINDOW = 0.05


def rel_rms(model: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Per column RMS(model - target) / (max - min of target)."""
    return rel_rms_kept(model, target, slice(None))


def rel_rms_kept(model: np.ndarray, target: np.ndarray, keep: np.ndarray | slice) -> np.ndarray:
    """Per column RMS(model - target) over the samples ``keep`` / the range of all of ``target``."""
    span = target.max(axis=0) - target.min(axis=0)
    return np.sqrt(np.mean((model - target)[keep] ** 2, axis=0)) / np.where(span > 0, span, 1.0)


def impact_excluded(t: np.ndarray, *touch_downs: np.ndarray, window: float = IMPACT_WINDOW) -> np.ndarray:
    """Mask of the samples ``t`` farther than ``window`` from every touch-down time of every walk."""
    keep = np.ones(t.size, dtype=bool)
    for td in touch_downs:
        for x in td:
            keep &= np.abs(t - x) > window
    return keep


def touch_down_shift_ms(reference: np.ndarray, other: np.ndarray) -> float:
    """Mean |time| (ms) from each touch-down of ``reference`` to the nearest one of ``other``."""
    if reference.size == 0 or other.size == 0:
        return float("nan")
    return float(1000 * np.mean(np.min(np.abs(reference[:, None] - other[None, :]), axis=1)))


def coupling_residuals(w_paper: np.ndarray) -> dict[str, float]:
    """RMS residual of each coupling line over the coupled component's range (paper axes)."""
    out = {}
    for name, (xi, yi) in (("Mx", (2, 3)), ("Mz", (0, 5))):
        x, y = w_paper[:, xi], w_paper[:, yi]
        a = np.stack([x, np.ones_like(x)], axis=1)
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        out[name] = float(np.sqrt(np.mean((y - a @ coef) ** 2)) / (y.max() - y.min()))
    return out


def periodicity(q: np.ndarray, t: np.ndarray, period: float, t0: float, t1: float) -> list[float]:
    """Per joint: max |q(t + T) - q(t)| over the steady cycles [t0, t1 - T], over the joint's range there."""
    dt = float(t[1] - t[0])
    shift = int(round(period / dt))
    sel = np.flatnonzero((t >= t0) & (t + period <= t1))
    diff = np.abs(q[sel + shift] - q[sel]).max(axis=0)
    span = q[sel[0]:sel[-1] + shift + 1].max(axis=0) - q[sel[0]:sel[-1] + shift + 1].min(axis=0)
    return (diff / np.where(span > 0, span, 1.0)).tolist()


def settle_start(dt: float, frame_skip: int) -> tuple[int, int]:
    """``(control step, physics step)`` index of the first sample after :data:`SETTLE_S` (the reset's settling)."""
    j0 = int(np.ceil(SETTLE_S / dt - 1e-9))
    return j0, j0 * frame_skip


@dataclass
class Samples:
    """The samples every wrench comparison uses: the walks' common length after the settling (:data:`SETTLE_S`).

    ``physics`` / ``control``: the physics-step and control-step slices; ``t``: the physics-step samples' times;
    ``full``, ``emulator``, ``rigid``: the three torsos' measured waist wrenches there, paper axes;
    ``n``: the control steps the walks have in common; ``span``: each component's range in ``full``;
    ``keep`` / ``keep_rigid``: the samples farther than :data:`IMPACT_WINDOW` from every touch-down of the full
    walk and the emulator's / rigid torso's; ``full_tick``: the full walk's diagnostic forward-pass wrench at the
    control ticks (paper axes).
    """

    n_phys: int
    n: int
    j0: int
    physics: slice
    control: slice
    t: np.ndarray
    full: np.ndarray
    emulator: np.ndarray
    rigid: np.ndarray
    span: np.ndarray
    keep: np.ndarray
    keep_rigid: np.ndarray
    full_tick: np.ndarray


def compared_samples(walks: Walks) -> Samples:
    """The :class:`Samples` of the walks at the robot's own torque limits (the perturbed walk included)."""
    from biped_envs.torso_wrench import package_to_paper

    full, emu, rigid = walks.full, walks.emulator, walks.rigid
    # the waist sensor at every physics step (M samples; walk()), the walks' common length
    n_phys = min(len(x["wrench"]) for x in (full, emu, rigid, walks.perturbed))
    fs = full["frame_skip"]
    n = n_phys // fs  # control steps
    j0, i0 = settle_start(full["dt"], fs)  # the first control / physics step after the reset's settling
    ph, tk = slice(i0, n_phys), slice(j0, n)
    t = full["t_wrench"][ph]
    paper_full = package_to_paper(full["wrench"][ph])
    return Samples(n_phys, n, j0, ph, tk, t, paper_full, package_to_paper(emu["wrench"][ph]),
                   package_to_paper(rigid["wrench"][ph]), paper_full.max(axis=0) - paper_full.min(axis=0),
                   impact_excluded(t, full["touch_downs"], emu["touch_downs"]),
                   impact_excluded(t, full["touch_downs"], rigid["touch_downs"]),
                   package_to_paper(full["wrench_tick_forward"][tk]))


def unsaturated_samples(walks: Walks) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The full and the emulator walk at torque limits x :data:`UNSATURATED_TORQUE_SCALE`: their waist wrenches
    (paper axes) after the settling over their common length, and the samples away from their touch-downs."""
    from biped_envs.torso_wrench import package_to_paper

    full, emu = walks.unsaturated_full, walks.unsaturated_emulator
    ph = slice(settle_start(full["dt"], full["frame_skip"])[1], min(len(full["wrench"]), len(emu["wrench"])))
    keep = impact_excluded(full["t_wrench"][ph], full["touch_downs"], emu["touch_downs"])
    return package_to_paper(full["wrench"][ph]), package_to_paper(emu["wrench"][ph]), keep


def per_component(prefix: str, values: Any) -> dict[str, float]:
    """``{prefix + component: value}`` over the paper-axes components :data:`PAPER_NAMES`."""
    return {f"{prefix}{c}": float(v) for c, v in zip(PAPER_NAMES, values)}


def rel_rms_metrics(rel: dict[str, np.ndarray], *keys: str) -> dict[str, float]:
    """The metrics ``rel_rms_<key><component>`` of the comparisons ``keys`` of :func:`wrench_errors` (``rel``), in
    that order."""
    return {k: v for key in keys for k, v in per_component(f"rel_rms_{key}", rel[key]).items()}


def wrench_errors(walks: Walks, s: Samples, w_fixed: np.ndarray) -> dict[str, np.ndarray]:
    """Every wrench comparison's per-component relative RMS error (:func:`rel_rms`; paper axes), by its key (the
    ``rel_rms_<key><component>`` metrics, the rows of the report's table):

    * ``""``, ``"rigid_"``: the emulator's / rigid torso's walk against the full torso's; ``"impact_excluded_"``,
      ``"rigid_impact_excluded_"``: the same without the samples within :data:`IMPACT_WINDOW` of a touch-down of
      either walk; ``"full_perturbed_"``: the perturbed full walk;
    * ``"unsaturated_"``, ``"unsaturated_impact_excluded_"``: the emulator at torque limits x
      :data:`UNSATURATED_TORQUE_SCALE` against the full torso at those limits;
    * ``"tick_forward_"``: both walks' wrench from the diagnostic forward pass at each control tick;
    * ``"same_base_"``, ``"same_base_rigid_"``: both torsos moved along the full walk's pelvis motion (central
      differences, :func:`moving_base_wrench`), against the full torso moved alike; ``"same_base_instant_"``,
      ``"same_base_instant_rigid_"``: the same at the walk's instantaneous states (:func:`instant_base_wrench`),
      against the measured wrench;
    * ``"fixed_base_"``: the RPPP on a fixed base (its wrench ``w_fixed``) against the fixed-base target.
    """
    from biped_envs.robots.torso import EMULATOR_JOINTS
    from biped_envs.torso_wrench import package_to_paper

    full, emu, rigid, sol = walks.full, walks.emulator, walks.rigid, walks.solution
    ph, tk, j0 = s.physics, s.control, s.j0
    # the same comparison on one pelvis motion: the full walk's, both torsos moved along it (inverse dynamics)
    model, dt = full["task"].model, full["dt"]
    same_full = moving_base_wrench(model, full["qpos"], dt)
    emu_model, rigid_model = emu["task"].model, rigid["task"].model
    same_emu = moving_base_wrench(emu_model, transfer_qpos(model, emu_model, full["qpos"], dict(
        zip(EMULATOR_JOINTS, sol.q.T))), dt)
    same_rigid = moving_base_wrench(rigid_model, transfer_qpos(model, rigid_model, full["qpos"], {}), dt)
    # the same with the walk's instantaneous state at every physics step (impacts included), against the sensor;
    # the emulator's joints on its solved trajectory, interpolated to the physics steps
    state = (full["qpos_phys"][ph], full["qvel_phys"][ph], full["qacc_phys"][ph])
    emu_joints = {j: tuple(np.interp(s.t, full["t"], x[:, i]) for x in (sol.q, sol.qd, sol.qdd))
                  for i, j in enumerate(EMULATOR_JOINTS)}
    inst_emu = instant_base_wrench(emu_model, *transfer_state(model, emu_model, state, emu_joints))
    inst_rigid = instant_base_wrench(rigid_model, *transfer_state(model, rigid_model, state, {}))
    u_full, u_emu, u_keep = unsaturated_samples(walks)
    return {
        "": rel_rms(s.emulator, s.full),
        "rigid_": rel_rms(s.rigid, s.full),
        "impact_excluded_": rel_rms_kept(s.emulator, s.full, s.keep),
        "rigid_impact_excluded_": rel_rms_kept(s.rigid, s.full, s.keep_rigid),
        "full_perturbed_": rel_rms(package_to_paper(walks.perturbed["wrench"][ph]), s.full),
        "unsaturated_": rel_rms(u_emu, u_full),
        "unsaturated_impact_excluded_": rel_rms_kept(u_emu, u_full, u_keep),
        "tick_forward_": rel_rms(package_to_paper(emu["wrench_tick_forward"][tk]), s.full_tick),
        "same_base_": rel_rms(package_to_paper(same_emu[j0:]), package_to_paper(same_full[j0:])),
        "same_base_rigid_": rel_rms(package_to_paper(same_rigid[j0:]), package_to_paper(same_full[j0:])),
        "same_base_instant_": rel_rms(package_to_paper(inst_emu), s.full),
        "same_base_instant_rigid_": rel_rms(package_to_paper(inst_rigid), s.full),
        "fixed_base_": rel_rms(package_to_paper(w_fixed), package_to_paper(walks.target)),
    }


def yaw_mrad(w: dict[str, Any], k: int) -> float:
    """The pelvis yaw (mrad) of walk ``w`` at control step ``k`` (the plan walks straight: yaw 0)."""
    a = int(w["task"].model.jnt_qposadr[w["task"].model.joint("root").id]) + 3
    qw, qx, qy, qz = w["qpos"][k, a:a + 4]
    return float(1000 * np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))


def heading_mrad(x: dict[str, Any], ref: dict[str, Any]) -> float:
    """|pelvis yaw difference| (mrad) at the walks' last common control step."""
    k = min(len(x["qpos"]), len(ref["qpos"])) - 1
    return abs(yaw_mrad(x, k) - yaw_mrad(ref, k))


def diff_mm(x: dict[str, Any], ref: dict[str, Any], key: str) -> float:
    """RMS (mm) of the norm of ``x[key] - ref[key]`` over the walks' common control steps."""
    k = min(len(x[key]), len(ref[key]))
    d = x[key][:k] - ref[key][:k]
    return float(1000 * np.sqrt(np.mean(np.sum(d ** 2, axis=1))))


def lower_body(walks: Walks) -> dict[str, dict[str, Any]]:
    """The lower-body table: per walk, its ZMP tracking, ZMP / pelvis / touch-down / heading differences against
    the full torso's walk at the same torque limits, and its actuator saturation."""
    full, unsat_full = walks.full, walks.unsaturated_full
    unsat = f"torque_scale {UNSATURATED_TORQUE_SCALE:g}"
    return {name: {"zmp_rms_mm": x["zmp_rms_mm"], "zmp_diff_rms_mm": diff_mm(x, ref, "zmp"),
                   "pelvis_diff_rms_mm": diff_mm(x, ref, "pelvis"), "steps_completed": x["steps_completed"],
                   "touch_down_shift_ms": touch_down_shift_ms(ref["touch_downs"], x["touch_downs"]),
                   "heading_diff_end_mrad": heading_mrad(x, ref), "heading_end_mrad": yaw_mrad(x, -1),
                   "at_limit_fraction": x["saturation"]["at_limit_fraction"],
                   "peak_force_ratio": x["saturation"]["peak_force_ratio"]}
            for name, x, ref in (("full", full, full), ("full, perturbed", walks.perturbed, full),
                                 ("rigid", walks.rigid, full), ("emulator", walks.emulator, full),
                                 (f"full, {unsat}", unsat_full, unsat_full),
                                 (f"rigid, {unsat}", walks.unsaturated_rigid, unsat_full),
                                 (f"emulator, {unsat}", walks.unsaturated_emulator, unsat_full))}


def reproduction_table(walks: Walks, design: EmulatorDesign, w_fixed: np.ndarray) -> tuple[
        dict[str, dict[str, float] | None], dict[str, str]]:
    """Which components each mechanism reproduces (the paper's negative results): RR and RPP (scaled Tables 1-2)
    by their GSE (periodic) and the RPPP by its first-integral solution (the replayed one, its fixed-base wrench
    ``w_fixed``), on the fixed-base
    target over whole steady gait cycles; per component the RMS error over the std, means removed.

    Returns:
        ``(table, unsolved)``: mechanism -> {component: error}, None for a mechanism without a bounded periodic
        solution (it reproduces none of its inputs), whose reason is in ``unsolved``.
    """
    from biped_envs.torso_wrench import COMPONENTS, PAPER_COMPONENT, NoPeriodicSolution, reproduction_errors

    full, target = walks.full, walks.target
    dt, period = full["dt"], full["gait_period"]
    mech = scaled_mechanisms(design.body.mass, design.a)
    k0 = int(round((full["first_touch_down"] + period) / dt))  # whole steady gait cycles: a periodic window
    cycles = max(1, int((full["last_touch_down"] - period - k0 * dt) // period))
    window = slice(k0, k0 + int(round(cycles * period / dt)))
    table: dict[str, dict[str, float] | None] = {}
    unsolved: dict[str, str] = {}
    for m in ("RR", "RPP"):
        try:
            comps = reproduction_errors(target[window], dt, m, mech[m], centred=True)[0]
        except NoPeriodicSolution as err:
            table[m], unsolved[m] = None, str(err)
            continue
        table[m] = {PAPER_COMPONENT[c][0]: v for c, v in comps.items()}
    # the emulator's own row: its first-integral solution (the one replayed) over the same window
    fixed_c, target_c = (x[window] - x[window].mean(axis=0) for x in (w_fixed, target))
    err = np.sqrt(np.mean((fixed_c - target_c) ** 2, axis=0)) / np.maximum(target_c.std(axis=0), 1e-12)
    table["RPPP"] = {PAPER_COMPONENT[c][0]: float(e) for c, e in zip(COMPONENTS, err)}
    return table, unsolved


@dataclass
class TorsoMetrics:
    """The experiment's numbers: ``metrics`` (results.json), the ``lower`` body table, the mechanisms' reproduction
    ``table``, the full torso's ``couplings`` (k1, k2, R²) and coupling ``residual``, the ``targets`` met, and the
    compared ``samples`` (for the figures)."""

    metrics: dict[str, Any]
    lower: dict[str, dict[str, Any]]
    table: dict[str, dict[str, float] | None]
    couplings: dict[str, float]
    residual: dict[str, float]
    targets: dict[str, bool]
    samples: Samples


def torso_metrics(walks: Walks, design: EmulatorDesign) -> TorsoMetrics:
    """Every number of the report and of results.json from the experiment's ``walks``."""
    from biped_envs.robots.torso import EMULATOR_JOINTS
    from biped_envs.torso_wrench import fit_couplings, mechanism_wrench, package_to_paper

    full, emu, sol = walks.full, walks.emulator, walks.solution
    s = compared_samples(walks)
    w_fixed = mechanism_wrench("RPPP", sol.q, sol.qd, sol.qdd, design.params)
    rel = wrench_errors(walks, s, w_fixed)
    lower = lower_body(walks)
    table, unsolved = reproduction_table(walks, design, w_fixed)
    w_full, fs, n, tk = full["wrench"], full["frame_skip"], s.n, s.control
    t, period = full["t"], full["gait_period"]
    couplings = fit_couplings(w_full[s.physics])
    residual = coupling_residuals(s.full)
    residual_unsat = coupling_residuals(unsaturated_samples(walks)[0])
    whole = package_to_paper(w_full[:s.n_phys])
    # the diagnostic: the full walk's wrench from a forward pass at each tick's state with the ctrl it ended with,
    # and how far it lies off the sensor's next physics step, against the sensor's own steps
    next_step = package_to_paper(w_full[(s.j0 + 1) * fs:s.n_phys:fs])
    tick_offset = np.sqrt(np.mean((s.full_tick[:len(next_step)] - next_step) ** 2, axis=0)) / s.span
    step_jump = np.sqrt(np.mean(np.diff(s.full, axis=0) ** 2, axis=0)) / s.span
    tracking = np.sqrt(np.mean((emu["q_emulator"][:n] - sol.q[:n]) ** 2, axis=0))
    inst_full = instant_base_wrench(full["task"].model, full["qpos_phys"][s.physics], full["qvel_phys"][s.physics],
                                    full["qacc_phys"][s.physics])
    periodic = periodicity(sol.q, t, period, full["first_touch_down"] + period, full["last_touch_down"] - period)
    released = {name: released_at_start(w["task"]) for name, w in (("full", full), ("emulator", emu))}
    unsat = f"torque_scale {UNSATURATED_TORQUE_SCALE:g}"
    u_full, u_emu, lumped = walks.unsaturated_full, walks.unsaturated_emulator, design.lumped
    metrics: dict[str, Any] = {
        "k1": couplings["k1"], "k2": couplings["k2"], "r2_k1": couplings["r2_k1"], "r2_k2": couplings["r2_k2"],
        **rel_rms_metrics(rel, ""),
        "zmp_diff_rms_mm": lower["emulator"]["zmp_diff_rms_mm"],
        "zmp_rms_mm_full": full["zmp_rms_mm"], "zmp_rms_mm_emulator": emu["zmp_rms_mm"],
        "zmp_diff_rms_mm_rigid": lower["rigid"]["zmp_diff_rms_mm"],
        "pelvis_diff_rms_mm_emulator": lower["emulator"]["pelvis_diff_rms_mm"],
        "pelvis_diff_rms_mm_rigid": lower["rigid"]["pelvis_diff_rms_mm"],
        **rel_rms_metrics(rel, "rigid_", "impact_excluded_", "rigid_impact_excluded_", "full_perturbed_",
                          "tick_forward_"),
        **per_component("tick_forward_offset_", tick_offset),
        **per_component("physics_step_jump_", step_jump),
        **rel_rms_metrics(rel, "unsaturated_", "unsaturated_impact_excluded_"),
        **{f"coupling_residual_unsaturated_{c}": v for c, v in residual_unsat.items()},
        "zmp_diff_rms_mm_unsaturated": lower[f"emulator, {unsat}"]["zmp_diff_rms_mm"],
        "zmp_rms_mm_full_unsaturated": u_full["zmp_rms_mm"],
        "touch_down_shift_ms_unsaturated": lower[f"emulator, {unsat}"]["touch_down_shift_ms"],
        "unsaturated_torque_scale": UNSATURATED_TORQUE_SCALE,
        "saturation": {name: w["saturation"] for name, w in (
            ("full", full), ("emulator", emu), ("rigid", walks.rigid), ("full, perturbed", walks.perturbed),
            (f"full, {unsat}", u_full), (f"rigid, {unsat}", walks.unsaturated_rigid), (f"emulator, {unsat}", u_emu))},
        "impact_window_s": IMPACT_WINDOW,
        "impact_excluded_kept_fraction": float(s.keep.mean()),
        "pelvis_diff_rms_mm_full_perturbed": lower["full, perturbed"]["pelvis_diff_rms_mm"],
        "touch_down_shift_ms_emulator": lower["emulator"]["touch_down_shift_ms"],
        "touch_down_shift_ms_rigid": lower["rigid"]["touch_down_shift_ms"],
        "touch_down_shift_ms_full_perturbed": lower["full, perturbed"]["touch_down_shift_ms"],
        "emulator_tracking_rms": dict(zip(EMULATOR_JOINTS, tracking.tolist())),
        **rel_rms_metrics(rel, "fixed_base_", "same_base_", "same_base_rigid_", "same_base_instant_",
                          "same_base_instant_rigid_"),
        **{f"coupling_residual_{c}": v for c, v in residual.items()},
        **{f"coupling_residual_tick_forward_{c}": v for c, v in coupling_residuals(s.full_tick).items()},
        **{f"{k}_tick_forward": v for k, v in fit_couplings(full["wrench_tick_forward"][tk]).items()},
        "inverse_dynamics_check": float(np.max(np.abs(inst_full - w_full[s.physics])) / np.max(s.span)),
        "physics_step_s": float(s.t[1] - s.t[0]),
        "settle_s": SETTLE_S, "range": dict(zip(PAPER_NAMES, s.span.tolist())),
        "range_with_settling": dict(zip(PAPER_NAMES, (whole.max(axis=0) - whole.min(axis=0)).tolist())),
        "periodicity": dict(zip(EMULATOR_JOINTS, periodic)),
        "joint_span": dict(zip(EMULATOR_JOINTS, (sol.q.max(axis=0) - sol.q.min(axis=0)).tolist())),
        **{f"{k}_fixed_base": v for k, v in fit_couplings(walks.target).items()},
        "upper_body_mass_kg": design.body.mass, "emulator_a_m": design.a,
        "waist_inertia_max_rel_diff": design.inertia_diff,
        **{f"released_inertia_{name}": v for name, v in released.items()},
        "composite_inertia": [*np.diag(lumped.inertia).tolist(), *([lumped.mass] * 3)],
        "steps_completed": full["steps_completed"], "com_height_m": float(full["task"].settings.com_height),
        "reproduction_unsolved": unsolved,
    }
    targets = torso_targets(metrics, couplings, residual, residual_unsat, full["zmp_rms_mm"])
    metrics["targets"] = targets
    return TorsoMetrics(metrics, lower, table, couplings, residual, targets, s)


def torso_targets(metrics: dict[str, Any], couplings: dict[str, float], residual: dict[str, float],
                  residual_unsat: dict[str, float], zmp_rms_mm_full: float) -> dict[str, bool]:
    """The targets: each RPPP input's relative RMS error at most :data:`TARGET_REL_RMS` and each coupled
    component's within the full torso's coupling residual, in the walk, on the same base and in the unsaturated
    walk; the emulator's ZMP difference below the full torso's ZMP tracking error; the paper's coupling signs."""
    targets = {}
    for label, prefix, res in (("walk", "rel_rms_", residual), ("same_base", "rel_rms_same_base_", residual),
                               ("unsaturated_walk", "rel_rms_unsaturated_", residual_unsat)):
        targets.update({f"{label}_{c}_le_10pct": bool(metrics[prefix + c] <= TARGET_REL_RMS) for c in INPUTS})
        targets.update({f"{label}_{c}_within_coupling_residual": bool(metrics[prefix + c] <= res[c])
                        for c in COUPLED})
    targets.update({
        "zmp_diff_below_tracking_error": bool(metrics["zmp_diff_rms_mm"] < zmp_rms_mm_full),
        "k1_positive": bool(couplings["k1"] > 0), "k2_negative": bool(couplings["k2"] < 0),
    })
    return targets
