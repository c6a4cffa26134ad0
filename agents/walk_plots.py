"""Figures of a walking pattern: the planned (and optionally measured) ZMP and CoM over the
support polygons (sole rectangles of the plan), top view and x/y against time, and the foot
trajectories (x, z against time). matplotlib with the non-interactive Agg backend."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from biped_envs.gait import FEET, FootstepPlan, LEFT
from biped_envs.physics import sole_corners

from .plots import save_figure


def plot_walk(pattern: Mapping[str, np.ndarray], plan: FootstepPlan, path: str | Path,
              sole_length: float, sole_width: float, measured_zmp: np.ndarray | None = None,
              measured_com: np.ndarray | None = None, measured_t: np.ndarray | None = None,
              title: str = "") -> Path:
    """Save a 4-panel figure of a pattern from :meth:`WalkingPatternGenerator.trajectory`.

    Panels: top view (soles of the plan, ZMP reference, cart-table ZMP, CoM, measured ZMP/CoM);
    x against time; y against time (with each stance sole's extent shaded); foot x and z against
    time. ``measured_*`` are ``(n, 2)`` arrays at times ``measured_t`` (default the pattern's).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    t = pattern["t"]
    mt = t if measured_t is None else measured_t
    fig = plt.figure(figsize=(11, 10))
    gs = fig.add_gridspec(3, 2, height_ratios=[1.3, 1, 1])
    top = fig.add_subplot(gs[0, :])
    corners = sole_corners(plan.positions, plan.yaw, sole_length, sole_width)
    for i, c in enumerate(corners):
        color = "tab:blue" if plan.side[i] == LEFT else "tab:orange"
        top.add_patch(Polygon(c, closed=True, fill=True, alpha=0.15, color=color, lw=1))
        top.add_patch(Polygon(c, closed=True, fill=False, color=color, lw=0.8))
        top.annotate(str(i), plan.positions[i], fontsize=7, ha="center", va="center", color=color)
    top.plot(*pattern["zmp_ref"].T, "k--", lw=1.2, label="ZMP reference")
    top.plot(*pattern["zmp"].T, color="tab:red", lw=1.0, label="ZMP (cart-table)")
    top.plot(*pattern["com"][:, :2].T, color="tab:green", lw=1.4, label="CoM")
    if measured_zmp is not None:
        top.plot(*np.asarray(measured_zmp).T, color="tab:purple", lw=0.8, label="ZMP measured")
    if measured_com is not None:
        top.plot(*np.asarray(measured_com)[:, :2].T, color="tab:olive", lw=0.8, label="CoM measured")
    top.set_aspect("equal")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.grid(alpha=0.3)
    top.legend(loc="upper left", fontsize=8, ncol=3)
    top.set_title(title or "walking pattern: top view (blue left, orange right soles)")

    for col, axis in enumerate("xy"):
        ax = fig.add_subplot(gs[1, col])
        ax.plot(t, pattern["zmp_ref"][:, col], "k--", lw=1.2, label="ZMP reference")
        ax.plot(t, pattern["zmp"][:, col], color="tab:red", lw=1.0, label="ZMP (cart-table)")
        ax.plot(t, pattern["com"][:, col], color="tab:green", lw=1.4, label="CoM")
        if measured_zmp is not None:
            ax.plot(mt, np.asarray(measured_zmp)[:, col], color="tab:purple", lw=0.8, label="ZMP measured")
        if measured_com is not None:
            ax.plot(mt, np.asarray(measured_com)[:, col], color="tab:olive", lw=0.8, label="CoM measured")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{axis} (m)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7)
        err = 1000.0 * np.abs(pattern["zmp"][:, col] - pattern["zmp_ref"][:, col])
        ax.set_title(f"{axis}: ZMP tracking max {err.max():.2f} mm, RMS {np.sqrt(np.mean(err ** 2)):.2f} mm",
                     fontsize=9)

    names = {1: "left", -1: "right"}
    axx = fig.add_subplot(gs[2, 0])
    axz = fig.add_subplot(gs[2, 1])
    for f, sd in enumerate(FEET):
        axx.plot(t, pattern["feet_pos"][:, f, 0], lw=1.2, label=f"{names[sd]} foot x")
        axz.plot(t, 1000.0 * pattern["feet_pos"][:, f, 2], lw=1.2, label=f"{names[sd]} foot z")
    axx.set_xlabel("t (s)")
    axx.set_ylabel("x (m)")
    axz.set_xlabel("t (s)")
    axz.set_ylabel("z (mm)")
    for ax in (axx, axz):
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    return save_figure(fig, Path(path))
