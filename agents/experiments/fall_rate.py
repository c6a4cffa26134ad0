"""Fall rate against push size: the random-push protocol of ``biped eval`` at several impulses, per policy.

A cell is one policy at one impulse J: ``episodes`` seeded episodes (episode i from ``reset(seed=seed + i)``, the
same seeds in every cell) with the env kwargs ``pushes=true push_impulse=[J, J]``: pushes of J N s in random
horizontal directions, every 2-4 s (the config's ``push.interval``) over the whole episode, on the pelvis. The
cell reports the fall rate with its Wilson 95 % interval (:func:`agents.evaluate.wilson_interval`) and the steps
completed. Each impulse also gets the capture point's jump ``delta_xi = J / (m omega)`` (LIPM; Pratt et al. 2006)
and its fraction of the leg (:func:`agents.experiments.push_sweep.capture_point_jump`).

The JSON is rewritten after every cell; ``resume=True`` keeps the cells of an existing file made with the same
env, env kwargs, seed and episodes and runs only the missing ones (an interrupted curve loses at most one cell).
"""

from __future__ import annotations

import json
import math
import os
import textwrap
from pathlib import Path
from typing import Any, Sequence

import gymnasium as gym

from ..evaluate import evaluate
from ..provenance import versions
from ..registry import make_policy
from .plots import save_figure
from .push_sweep import capture_point_jump

#: env kwargs every cell sets itself
CELL_KWARGS = ("pushes", "push_impulse", "push_schedule")


def check_impulses(impulses: Sequence[float]) -> list[float]:
    """Impulses (N s): a non-empty sequence of finite numbers >= 0, in increasing order."""
    values = list(impulses)
    if not values or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
                             for v in values) or values != sorted(values):
        raise ValueError(f"impulses={impulses!r} must be finite numbers >= 0 (N s) in increasing order")
    return [float(v) for v in values]


def _write_atomic(path: Path, result: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(result, indent=2))
    os.replace(tmp, path)


def fall_rate_curve(env_id: str, policies: Sequence[tuple[str, str, dict[str, Any]]], impulses: Sequence[float],
                    episodes: int = 20, seed: int = 0, num_envs: int = 1, env_kwargs: dict | None = None,
                    json_path: str | os.PathLike | None = None, resume: bool = False,
                    progress: bool = True) -> dict[str, Any]:
    """The JSON-able curve (module docstring) of ``policies`` (from
    :func:`agents.experiments.compare.parse_policy_specs`) at ``impulses``."""
    impulses = check_impulses(impulses)
    env_kwargs = dict(env_kwargs or {})
    for key in CELL_KWARGS:
        if key in env_kwargs:
            raise ValueError(f"env kwarg {key!r} is set by the fall-rate curve; leave it out")
    env = gym.make(env_id, **env_kwargs)
    try:
        mass, omega, leg = capture_point_jump(env.unwrapped.task)
    finally:
        env.close()
    head = {"env": env_id, "env_kwargs": env_kwargs, "seed": seed, "episodes": episodes}
    result: dict[str, Any] = {**head, "impulses": impulses, "mass": mass, "omega": omega, "leg_length": leg,
                              "delta_xi_mm": [1000.0 * j / (mass * omega) for j in impulses],
                              "leg_fraction": None if leg is None else [j / (mass * omega) / leg for j in impulses],
                              "rows": [{"policy": label, "cells": []} for label, _, _ in policies]}
    path = Path(json_path) if json_path is not None else None
    if resume and path is not None and path.exists():
        old = json.loads(path.read_text())
        if {k: old.get(k) for k in head} != head:
            raise ValueError(f"resume: {str(path)!r} holds another curve ({ {k: old.get(k) for k in head} }); "
                             "use another --json or leave --resume out")
        done = {r["policy"]: r["cells"] for r in old.get("rows", [])}
        for row in result["rows"]:
            row["cells"] = [c for c in done.get(row["policy"], []) if c["impulse_ns"] in impulses]
    for row, (_, name, kwargs) in zip(result["rows"], policies):
        have = {c["impulse_ns"] for c in row["cells"]}
        for j in impulses:
            if j in have:
                continue

            def factory(venv: Any, name: str = name, kwargs: dict = kwargs) -> Any:
                return make_policy(name, venv, **kwargs)
            out = evaluate(env_id, factory, episodes, seed=seed, num_envs=num_envs,
                           env_kwargs={**env_kwargs, "pushes": True, "push_impulse": [j, j]}, progress=progress,
                           trace_episodes=0)
            m = out["result"]["metrics"]
            row["cells"].append({"impulse_ns": j, "fall_rate": m["fall_rate"], "fall_rate_ci95": m["fall_rate_ci95"],
                                 "steps_completed": m.get("steps_completed"),
                                 "steps_completed_min": m.get("steps_completed_min")})
            row["cells"].sort(key=lambda c: c["impulse_ns"])
            result["versions"] = versions()
            if path is not None:
                _write_atomic(path, result)
    result["versions"] = versions()
    if path is not None:
        _write_atomic(path, result)
    return result


def largest_safe_impulse(cells: Sequence[dict[str, Any]], max_fall_rate: float = 0.10) -> float | None:
    """The largest impulse of a row up to which every cell's fall rate is <= ``max_fall_rate`` (None if the
    first already exceeds it)."""
    best = None
    for c in sorted(cells, key=lambda c: c["impulse_ns"]):
        if c["fall_rate"] > max_fall_rate:
            break
        best = c["impulse_ns"]
    return best


def format_table(result: dict[str, Any]) -> str:
    """Markdown: one row per policy, one column per impulse (fall rate [95 % CI]), and the largest impulse with
    fall rate <= 0.10."""
    js = result["impulses"]
    head = ["policy"] + [f"{j:g} N·s (Δξ {d:.0f} mm)" for j, d in zip(js, result["delta_xi_mm"])] + ["≤ 0.10 up to"]
    lines = [f"{result['env']}, seed {result['seed']}, {result['episodes']} episodes per cell, pushes every 2-4 s "
             "in random directions", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in result["rows"]:
        cells = {c["impulse_ns"]: c for c in row["cells"]}
        out = [f"`{row['policy']}`"]
        for j in js:
            c = cells.get(j)
            out.append("–" if c is None else
                       f"{c['fall_rate']:.2f} [{c['fall_rate_ci95'][0]:.2f}, {c['fall_rate_ci95'][1]:.2f}]")
        safe = largest_safe_impulse(row["cells"])
        out.append("–" if safe is None else f"{safe:g} N·s")
        lines.append("| " + " | ".join(out) + " |")
    return "\n".join(lines)


def plot_fall_rate(result: dict[str, Any], path: str | os.PathLike) -> str:
    """Fall rate (Wilson 95 % bars) against the impulse, one line per policy; the top axis in delta_xi (mm)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 4.2))
    js = result["impulses"]
    nudge = 0.012 * (max(js) - min(js) or 1.0)       # policies side by side at each impulse (equal rates overlap)
    for n, row in enumerate(result["rows"]):
        cells = sorted(row["cells"], key=lambda c: c["impulse_ns"])
        if not cells:
            continue
        j = np.array([c["impulse_ns"] for c in cells]) + (n - 0.5 * (len(result["rows"]) - 1)) * nudge
        f = np.array([c["fall_rate"] for c in cells])
        ci = np.array([c["fall_rate_ci95"] for c in cells])
        label = textwrap.fill(row["policy"].replace(",", ", "), 48)
        ax.errorbar(j, f, yerr=[f - ci[:, 0], ci[:, 1] - f], marker="o", capsize=3, label=label)
    ax.axhline(0.10, color="0.5", ls=":", lw=1)
    ax.set_xlabel("push impulse J (N s)")
    ax.set_ylabel(f"fall rate ({result['episodes']} episodes)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    scale = 1000.0 / (result["mass"] * result["omega"])
    top = ax.secondary_xaxis("top", functions=(lambda x: x * scale, lambda x: x / scale))
    top.set_xlabel("capture-point jump Δξ = J / (m ω) (mm)")
    ax.set_title(f"{result['env']}: random pushes every 2-4 s", fontsize=10)
    return str(save_figure(fig, Path(path)))
