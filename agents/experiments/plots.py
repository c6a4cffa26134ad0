"""Figures of an evaluated episode: reference vs obtained angles, and the ZMP against the sole
(the thesis's figures). matplotlib with the non-interactive Agg backend."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np


def plot_tracking_and_zmp(trace: dict[str, np.ndarray], joints: Sequence[str], sole: Any, path: str | Path,
                          title: str = "") -> Path:
    """Save a figure with one panel per joint (reference vs obtained, deg) and the ZMP x/y against
    the sole limits. ``sole`` is the FootSpec of a single clamped foot (its sole spans
    [-ankle_to_heel, length - ankle_to_heel] along x), or None for robots with several feet, whose
    panel shows the signed ZMP margin to the support polygon instead."""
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
    zmp = 1000.0 * trace["zmp"]
    axes[nj].plot(t, zmp[:, 0], color="tab:red", label="ZMP x")
    axes[nj + 1].plot(t, zmp[:, 1], color="tab:purple", label="ZMP y")
    if sole is not None:  # one clamped foot: the sole's extent in world coordinates
        heel, toe = -sole.ankle_to_heel, sole.length - sole.ankle_to_heel
        axes[nj].axhspan(1000 * heel, 1000 * toe, color="tab:green", alpha=0.12, label="sole")
        axes[nj + 1].axhspan(-500 * sole.width, 500 * sole.width, color="tab:green", alpha=0.12, label="sole")
    else:  # several feet: the signed margin to the support polygon says more than bands
        twin = axes[nj + 1].twinx()
        twin.plot(t, 1000.0 * trace["margin"], color="tab:green", lw=1.0, label="margin")
        twin.set_ylabel("ZMP margin (mm)")
    axes[nj].set_ylabel("ZMP x (mm)")
    axes[nj].legend(loc="upper right", fontsize=8)
    axes[nj + 1].set_ylabel("ZMP y (mm)")
    axes[nj + 1].set_xlabel("time (s)")
    axes[nj + 1].legend(loc="upper right", fontsize=8)
    for ax in axes[nj:]:
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return save_figure(fig, Path(path))


def save_figure(fig: Any, path: Path, names: list[str] | None = None, dpi: int = 110) -> Path:
    """Lay out ``fig``, write it to ``path`` (PNG; missing folders are made), close it and, with ``names``, record
    the file name there (the report lists of the ``reproduce`` experiments)."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    if names is not None:
        names.append(Path(path).name)
    return Path(path)
