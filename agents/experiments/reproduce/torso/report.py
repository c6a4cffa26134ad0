"""The paper-torso report (markdown): the couplings, the wrench-comparison table, the lower body across the torso
options and the mechanisms' reproduction table, with the text that reads them."""

from __future__ import annotations

from typing import Any

from .metrics import PAPER_NAMES, TorsoMetrics
from .runs import SERVO_INTERPOLATION

#: the rows of the report's wrench-comparison table: (label, key of :func:`.metrics.wrench_errors`); the labels'
#: ``{window_ms}`` is the touch-down window and ``{scale}`` the raised torque limits' factor
COMPARISON_ROWS: tuple[tuple[str, str], ...] = (
    ("emulator (walk replay)", ""),
    ("rigid torso (walk)", "rigid_"),
    ("emulator (walk), touch-downs ± {window_ms} ms left out", "impact_excluded_"),
    ("rigid (walk), touch-downs ± {window_ms} ms left out", "rigid_impact_excluded_"),
    ("full torso, gait amplitudes x (1 + 5e-4) (walk)", "full_perturbed_"),
    ("emulator (walk), torque limits x {scale:g} (legs unsaturated)", "unsaturated_"),
    ("the same, touch-downs ± {window_ms} ms left out", "unsaturated_impact_excluded_"),
    ("emulator vs full, both by the diagnostic forward pass at the ticks", "tick_forward_"),
    ("emulator on the full walk's pelvis motion", "same_base_"),
    ("rigid on the full walk's pelvis motion", "same_base_rigid_"),
    ("emulator on the full walk's pelvis, instantaneous accelerations", "same_base_instant_"),
    ("rigid on the full walk's pelvis, instantaneous accelerations", "same_base_instant_rigid_"),
    ("RPPP fixed base vs target", "fixed_base_"),
)


def _fmt(x: float) -> str:
    return f"{100 * x:.1f} %"


def _saturation_sentence(saturation: dict[str, dict[str, Any]], raised: float) -> str:
    """The report's account of the actuators at their force limits in each walk (:func:`walk`'s ``saturation``)."""
    tag = f"torque_scale {raised:g}"
    parts = []
    for name, v in saturation.items():
        if tag in name:
            continue
        top = sorted(v["actuators"].items(), key=lambda kv: -kv[1])[:2]
        parts.append(f"{name} {_fmt(v['at_limit_fraction'])}"
                     + (" (" + ", ".join(f"{a} {_fmt(f)}" for a, f in top) + ")" if top else ""))
    peak = max(v["peak_force_ratio"] for k, v in saturation.items() if tag in k)
    return ("At the robot's own limits an actuator is at its limit in this share of the physics steps: "
            + "; ".join(parts) + f". At {tag} none is (peak force / limit {peak:.2f}).")


def report_lines(env_id: str, r: TorsoMetrics) -> list[str]:
    """The report's body (markdown lines) for the walking env ``env_id`` from the experiment's numbers ``r``."""
    m, lower, table, couplings, residual, targets = r.metrics, r.lower, r.table, r.couplings, r.residual, r.targets
    window_ms = f"{m['impact_window_s'] * 1000:.0f}"
    lines = [
        f"Env `{env_id}`, policy `zmp-preview`, `servo_interpolation='{SERVO_INTERPOLATION}'` in every walk, the "
        "robot's own torque limits except in the rows and targets marked torque_scale "
        f"{m['unsaturated_torque_scale']:g}; full torso with `upper_body_motion='gait'`; CoM height "
        f"{m['com_height_m']:g} m in every walk. Upper body "
        f"{m['upper_body_mass_kg']:.3f} kg, its CoM {m['emulator_a_m'] * 1000:.1f} mm above the waist (the "
        "emulator's a). Paper axes: x walking, y vertical, z lateral.",
        "",
        "## Couplings (paper eqs. 1-2, fitted on the measured full-torso wrench)",
        "",
        "| coupling | slope | R² | paper sign | residual RMS / range |",
        "|---|---|---|---|---|",
        f"| Mx = k1 Fz | k1 = {couplings['k1']:.4f} m | {couplings['r2_k1']:.4f} | k1 > 0: "
        f"{'yes' if couplings['k1'] > 0 else 'no'} | {_fmt(residual['Mx'])} |",
        f"| Mz = k2 Fx | k2 = {couplings['k2']:.4f} m | {couplings['r2_k2']:.4f} | k2 < 0: "
        f"{'yes' if couplings['k2'] < 0 else 'no'} | {_fmt(residual['Mz'])} |",
        "",
        f"The wrench is the waist sensor at every {m['physics_step_s'] * 1000:.0f} ms physics step (the values each "
        f"step's forward pass computed). Every comparison leaves out the first {m['settle_s']:g} s, the reset's "
        "settling while the servos pick up the robot's weight from their unloaded start; the full torso's ranges "
        "without / with it: " + ", ".join(f"{c} {m['range'][c]:.3g} / {m['range_with_settling'][c]:.3g}"
                                         for c in PAPER_NAMES) + " (N, N m). The diagnostic forward pass at each "
        "control tick (the integrated state with "
        "the ctrl the step ended with, a pairing the simulation never computes) gives k1 = "
        f"{m['k1_tick_forward']:.4f} m (R² {m['r2_k1_tick_forward']:.3f}, residual "
        f"{_fmt(m['coupling_residual_tick_forward_Mx'])}), k2 = {m['k2_tick_forward']:.4f} m (R² "
        f"{m['r2_k2_tick_forward']:.3f}, residual {_fmt(m['coupling_residual_tick_forward_Mz'])}).",
        "",
        "On the fixed-base wrench (the upper body embedded at O, the paper's setting): "
        f"k1 = {m['k1_fixed_base']:.4f} m "
        f"(R² {m['r2_k1_fixed_base']:.3f}), k2 = {m['k2_fixed_base']:.4f} m (R² {m['r2_k2_fixed_base']:.3f}).",
        "",
        "## Emulator replay vs full torso (RMS error / full torso's range, per component)",
        "",
        "| | Fx | Fy | Fz | Mx | My | Mz |",
        "|---|---|---|---|---|---|---|",
        *(f"| {label.format(window_ms=window_ms, scale=m['unsaturated_torque_scale'])} | "
          + " | ".join(_fmt(m[f"rel_rms_{key}{c}"]) for c in PAPER_NAMES) + " |" for label, key in COMPARISON_ROWS),
        "",
        "Rows 1-2: closed-loop walks (each torso's own walk; the walks drift apart, see the lower-body table); "
        "rows 3-4 the same without the samples within the window around any touch-down of either walk "
        f"({_fmt(m['impact_excluded_kept_fraction'])} of the samples kept); row 5: the full torso's walk again with "
        "its gait-motion amplitudes changed by 0.05 %, the closed loop's own sensitivity. Rows 6-7: the full and the "
        f"emulator walk again with every torque limit x {m['unsaturated_torque_scale']:g} (the emulator on the "
        "trajectory solved from that full walk), against that full walk; its coupling residuals are "
        f"Mx {_fmt(m['coupling_residual_unsaturated_Mx'])}, Mz {_fmt(m['coupling_residual_unsaturated_Mz'])}. "
        + _saturation_sentence(m["saturation"], m["unsaturated_torque_scale"]) + " Row 8: both walks' "
        "wrench from a forward pass at each control tick's state with the ctrl the step ended with instead of the "
        "sensor: the position servos follow their ramped targets with a lag, and a target stopped for one "
        "physics step h takes kp qd h off each servo's force, an error the walks carry differently: in the full walk "
        "the "
        "forward pass at the tick is off the next physics step's sensor value by " + ", ".join(
            f"{c} {_fmt(m[f'tick_forward_offset_{c}'])}" for c in PAPER_NAMES) + " (RMS / range), while successive "
        "physics steps' sensor values differ by at most " + _fmt(max(m[f"physics_step_jump_{c}"] for c in PAPER_NAMES))
        + ". "
        "Rows 9-10: both torsos moved kinematically along the full walk's recorded pelvis motion (inverse dynamics; "
        "the emulator on its solved joint trajectories), so only the mechanisms differ; the pelvis' velocities "
        "and accelerations are central differences at the control step, which smooth the touch-down impacts. "
        "Rows 11-12: the same with the full walk's state and acceleration at every physics step (impacts "
        "included; against the measured wrench; the full torso's own inverse dynamics there reproduces its sensor "
        f"to {m['inverse_dynamics_check']:.1e} of the largest range). Row 13: the emulator on a fixed base (the "
        "paper's setting) against the fixed-base target.",
        "",
        "Composite inertia about the waist at rest, emulator vs upper body (rigid option): largest entry "
        f"difference {_fmt(m['waist_inertia_max_rel_diff'])} of the largest entry (the emulator keeps the "
        "diagonal of the upper body's inertia about its CoM and drops its products).",
        "",
        "Inertia the upper body's joints release at O (a pelvis acceleration leaves it behind: the Schur "
        "complement of the joints' block of the mass matrix, `released_inertia`), about x, y, z (kg m²) / along "
        "x, y, z (kg): full torso " + " / ".join(f"{v:.4g}" for v in m["released_inertia_full"]) + ", emulator "
        + " / ".join(f"{v:.4g}" for v in m["released_inertia_emulator"]) + ", of the composite "
        + " / ".join(f"{v:.4g}" for v in m["composite_inertia"]) + ". The emulator's stator matches the yaw "
        "entry; the RPPP with the paper's mass ratios releases in pitch only its fore-aft slider's m3 a² and "
        "along x only m3.",
        "",
        "Emulator joint tracking in the walk (RMS of measured - solved): " + ", ".join(
            f"{j} {v:.2e}" for j, v in m["emulator_tracking_rms"].items()) + " (rad, m).",
        "",
        "Targets: " + ", ".join(f"{k}: {'met' if v else 'NOT met'}" for k, v in targets.items()) + ".",
        "",
        "Emulator joint periodicity (max |q(t+T) - q(t)| over the steady cycles / range): "
        + ", ".join(f"{j} {_fmt(v)}" for j, v in m["periodicity"].items()) + "; joint spans "
        + ", ".join(f"{j} {v:.4f}" for j, v in m["joint_span"].items()) + " (rad, m).",
        "",
        "## Lower body across the torso options",
        "",
        "| torso | steps | ZMP tracking RMS (mm) | ZMP diff vs full RMS (mm) | pelvis diff vs full RMS (mm) | "
        "touch-down shift vs full (ms, mean) | heading at the end (mrad) | heading diff vs full at the end (mrad) | "
        "physics steps with an actuator at its limit | peak force / limit |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, v in lower.items():
        lines.append(f"| {name} | {v['steps_completed']} | {v['zmp_rms_mm']:.2f} | {v['zmp_diff_rms_mm']:.3f} | "
                     f"{v['pelvis_diff_rms_mm']:.3f} | {v['touch_down_shift_ms']:.1f} | {v['heading_end_mrad']:.1f} | "
                     f"{v['heading_diff_end_mrad']:.1f} | "
                     f"{_fmt(v['at_limit_fraction'])} | {v['peak_force_ratio']:.3f} |")
    lines += ["", f"The rows marked torque_scale {m['unsaturated_torque_scale']:g} compare against the full walk at "
              "those limits."]
    lines += [
        "",
        "## Which components each mechanism reproduces (paper sections 4.1-4.3)",
        "",
        "Fixed-base target (the upper body embedded at O, animated with its recorded joints) over whole steady "
        "gait cycles, each mechanism's GSE solved for its inputs (periodic); RMS error / std of the component, "
        "means removed (about 0: reproduced, about 1 or more: not). RR and RPP with the paper's Tables 1-2 scaled "
        "to the upper body (masses x M/54 kg, lengths x a/0.35 m); the RPPP row is the emulator's first-integral "
        "solution (the trajectories replayed in the walk).",
        "",
        "| mechanism | inputs | " + " | ".join(PAPER_NAMES) + " |",
        "|---|---|" + "---|" * len(PAPER_NAMES),
    ]
    inputs = {"RR": "My, Mz", "RPP": "My, Fy, Fz", "RPPP": "My, Fx, Fy, Fz"}
    for mech, comps in table.items():
        cells = (["no periodic solution"] + [""] * (len(PAPER_NAMES) - 1) if comps is None else
                 [f"{comps[c]:.2f}{' ✓' if comps[c] < 0.3 else ''}" for c in PAPER_NAMES])
        lines.append(f"| {mech} | {inputs[mech]} | " + " | ".join(cells) + " |")
    lines += [""] + [f"{mech}: {why}." for mech, why in m["reproduction_unsolved"].items()]
    lines += [
        "",
        "✓: error below 0.3 of the component's std. The paper's My (vertical moment) sums both sliders' "
        "terms here: the paper prints a minus before the m5 term, a sign error (tests/test_torso.py checks the "
        "analytic wrench against MuJoCo's sensors).",
        "",
        "Figures: `wrench_forces.png` (Fig. 9), `wrench_moments.png` (Fig. 10), `emulator_joints.png` (Fig. 11), "
        "`couplings.png`, `lower_body.png`.",
    ]
    return lines
