"""Figures of an evaluated episode: reference vs obtained angles, and the ZMP against the sole
(the thesis's figures). matplotlib with the non-interactive Agg backend."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np


def plot_tracking_and_zmp(trace: dict[str, np.ndarray], joints: Sequence[str], sole: Any, path: str | Path,
                          title: str = "") -> Path:
    """Save a figure with one panel per joint (reference vs obtained, deg) and the ZMP x/y against
    the sole limits. ``sole`` is the task's FootSpec; the clamped foot's sole centre is at the
    ankle + (length/2 - ankle_to_heel) along x."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = trace["t"]
    nj = len(joints)
    q = np.degrees(trace["obs"][:, :nj])
    rows = nj + 2
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.2 * rows), sharex=True)
    if trace["tracking_error"].size:
        ref = q - np.degrees(trace["tracking_error"])
    else:
        ref = None
    for j, name in enumerate(joints):
        ax = axes[j]
        if ref is not None:
            ax.plot(t, ref[:, j], "k--", lw=1.2, label="reference")
        ax.plot(t, q[:, j], lw=1.4, label="obtained")
        ax.set_ylabel(f"{name} (deg)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    heel = -sole.ankle_to_heel
    toe = sole.length - sole.ankle_to_heel
    zmp = 1000.0 * trace["zmp"]
    axes[nj].plot(t, zmp[:, 0], color="tab:red", label="ZMP x")
    axes[nj].axhspan(1000 * heel, 1000 * toe, color="tab:green", alpha=0.12, label="sole")
    axes[nj].set_ylabel("ZMP x (mm)")
    axes[nj].legend(loc="upper right", fontsize=8)
    axes[nj + 1].plot(t, zmp[:, 1], color="tab:purple", label="ZMP y")
    axes[nj + 1].axhspan(-500 * sole.width, 500 * sole.width, color="tab:green", alpha=0.12, label="sole")
    axes[nj + 1].set_ylabel("ZMP y (mm)")
    axes[nj + 1].set_xlabel("time (s)")
    axes[nj + 1].legend(loc="upper right", fontsize=8)
    for ax in axes[nj:]:
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
