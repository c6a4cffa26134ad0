"""The paper-torso figures: waist wrenches (paper Figs. 9-10), the emulator's joints (Fig. 11), the couplings and
the lower body across the torso options."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...plots import save_figure
from .metrics import PAPER_NAMES, TorsoMetrics
from .runs import Walks


def write_figures(out: Path, walks: Walks, r: TorsoMetrics) -> list[str]:
    """The report's PNGs in ``out`` (their names returned): the three torsos' wrenches (paper axes, at every compared
    physics step), the emulator's joints, the couplings and the lower body (the walks' common control steps)."""
    s = r.samples
    t_wrench, full, emu, rigid, n = s.t, s.full, s.emulator, s.rigid, s.n
    sol, wf, we, wr, couplings = walks.solution, walks.full, walks.emulator, walks.rigid, r.couplings
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_envs.robots.torso import EMULATOR_JOINTS

    names = []
    for fname, cols, unit, title in (("wrench_forces.png", (0, 1, 2), "N", "forces (paper Fig. 9)"),
                                     ("wrench_moments.png", (3, 4, 5), "N m", "moments (paper Fig. 10)")):
        fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
        for ax, c in zip(axes, cols):
            ax.plot(t_wrench, full[:, c], "k", lw=1.0, label=f"{PAPER_NAMES[c]} full torso")
            ax.plot(t_wrench, emu[:, c], "C3--", lw=0.9, label=f"{PAPER_NAMES[c]} emulator")
            ax.plot(t_wrench, rigid[:, c], "C0:", lw=0.8, label=f"{PAPER_NAMES[c]} rigid")
            ax.set_ylabel(f"{PAPER_NAMES[c]} ({unit})")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=3, loc="upper right")
        axes[0].set_title(f"Waist wrench on the upper body, {title}; paper axes")
        axes[-1].set_xlabel("t (s)")
        save_figure(fig, out / fname, names, dpi=100)

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for j, name in enumerate(EMULATOR_JOINTS):
        ax, scale, unit = (axes[0], 1.0, "rad") if j == 0 else (axes[1], 1000.0, "mm")
        ax.plot(wf["t"][:n], scale * sol.q[:n, j], lw=1, label=f"{name} ({unit}, solved)")
        ax.plot(we["t"][:n], scale * we["q_emulator"][:n, j], "k:", lw=0.6)
    axes[0].set_ylabel("yaw q1 (rad)")
    axes[1].set_ylabel("sliders q2..q4 (mm)")
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("Emulator joint motions (paper Fig. 11); dotted: measured in the replay")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save_figure(fig, out / "emulator_joints.png", names, dpi=100)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (xi, yi, k, r2, lab) in zip(axes, ((2, 3, couplings["k1"], couplings["r2_k1"], "k1"),
                                               (0, 5, couplings["k2"], couplings["r2_k2"], "k2"))):
        ax.plot(full[:, xi], full[:, yi], ".", ms=1.5)
        xs = np.linspace(full[:, xi].min(), full[:, xi].max(), 2)
        b = float(np.mean(full[:, yi] - k * full[:, xi]))
        ax.plot(xs, k * xs + b, "r", lw=1, label=f"{lab} = {k:.4f} m, R² = {r2:.3f}")
        ax.set_xlabel(f"{PAPER_NAMES[xi]} (N)")
        ax.set_ylabel(f"{PAPER_NAMES[yi]} (N m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Couplings Mx = k1 Fz, Mz = k2 Fx (paper eqs. 1-2), full torso")
    save_figure(fig, out / "couplings.png", names, dpi=100)

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for ax, (key, i, lab) in zip(axes, (("zmp", 1, "ZMP y (mm)"), ("zmp", 0, "ZMP x (mm)"),
                                        ("pelvis", 1, "pelvis y (mm)"))):
        if key == "zmp":
            ax.plot(wf["t"][:n], 1000 * wf["zmp_ref"][:n, i], "k--", lw=0.8, label="reference")
        for w, style, name in ((wf, "k", "full"), (we, "C3", "emulator"), (wr, "C0", "rigid")):
            ax.plot(w["t"][:n], 1000 * w[key][:n, i], style, lw=0.8, label=name)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("Lower body across the torso options")
    save_figure(fig, out / "lower_body.png", names, dpi=100)
    return names
