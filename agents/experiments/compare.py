"""Several policies on one env, the same seeds and episodes: one table, one JSON, one overlay figure.

Each policy is scored by :func:`agents.evaluate.evaluate` (episode i from ``reset(seed=seed + i)``),
so the rows differ only by the policy. Optionally :func:`agents.experiments.push_sweep.push_sweep` adds the
largest recoverable pelvis impulse per direction (its trials have their own length and push schedule:
the env kwargs ``episode_seconds`` / ``pushes`` / ``push_schedule`` apply to the evaluation only).
Policy specs: a registered controller, with
kwargs in brackets (``model-matching[variant=thesis]``), ``sb3:PATH`` (a run directory, or a model zip with its
``[vecnormalize=FILE]``) or a shipped agent's name.

JSON: ``{"env", "seed", "episodes", "rows": [{"policy", "metrics": {...}}], "versions"}``, the metrics of
:func:`agents.evaluate.evaluate` (the walking envs' ``distance_m``, ``steps_completed`` and ``steps_completed_min``
among them, also columns of the table).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from ..evaluate import evaluate
from ..provenance import versions
from ..registry import is_known_policy, make_policy
from .plots import save_figure

#: env kwargs the push sweep sets itself
SWEEP_KWARGS = ("episode_seconds", "pushes", "push_schedule")


def parse_policy_specs(text: str) -> list[tuple[str, str, dict[str, Any]]]:
    """``"pid,model-matching[variant=thesis],sb3:runs/x"`` -> [(label, name, kwargs), ...].

    Commas inside brackets separate kwargs; values are YAML literals.
    """
    specs, depth, current = [], 0, ""
    for ch in text:
        depth += ch == "["
        depth -= ch == "]"
        if ch == "," and depth == 0:
            specs.append(current)
            current = ""
        else:
            current += ch
    specs.append(current)
    out = []
    for spec in (s.strip() for s in specs):
        if not spec:
            raise ValueError(f"policies={text!r} holds an empty entry")
        name, kwargs = spec, {}
        if spec.endswith("]") and "[" in spec:
            name, _, inner = spec[:-1].partition("[")
            for pair in filter(None, (p.strip() for p in inner.split(","))):
                key, sep, value = pair.partition("=")
                if not sep or not key:
                    raise ValueError(f"policy {spec!r}: kwargs must be key=value, got {pair!r}")
                kwargs[key] = yaml.safe_load(value)
        if not is_known_policy(name):
            raise ValueError(f"policy {name!r} is not known (a registered controller, sb3:PATH or a shipped agent)")
        out.append((spec, name, kwargs))
    labels = [s[0] for s in out]
    if len(set(labels)) != len(labels):
        raise ValueError(f"policies={text!r} names a policy twice")
    return out


def compare(env_id: str, policies: Sequence[tuple[str, str, dict[str, Any]]], episodes: int, seed: int = 0,
            num_envs: int = 1, env_kwargs: dict | None = None, push: bool = False,
            push_kwargs: dict | None = None, progress: bool = True) -> tuple[dict[str, Any], dict[str, Any]]:
    """(JSON-able result, {label: first-episode trace arrays}) for ``policies`` (from :func:`parse_policy_specs`)."""
    rows, traces = [], {}
    for label, name, kwargs in policies:
        def factory(env: Any, name: str = name, kwargs: dict = kwargs) -> Any:
            return make_policy(name, env, **kwargs)

        out = evaluate(env_id, factory, episodes, seed=seed, num_envs=num_envs, env_kwargs=env_kwargs,
                       progress=progress)
        row: dict[str, Any] = {"policy": label, "metrics": out["result"]["metrics"]}
        if out["result"].get("interrupted"):
            row["interrupted"] = True
        if push:
            from .push_sweep import push_sweep
            own = {k: v for k, v in dict(env_kwargs or {}).items() if k not in SWEEP_KWARGS}
            sweep = push_sweep(env_id, factory, seed=seed, env_kwargs=own, progress=progress,
                               **dict(push_kwargs or {}))
            row["push_sweep"] = {r["direction"]: {"max_recoverable_impulse": r["max_recoverable_impulse"],
                                                  "bracketed": r["bracketed"],
                                                  "ankle_only_bound": r["ankle_only_bound"]}
                                 for r in sweep["directions"]}
        rows.append(row)
        if out["traces"]:
            traces[label] = out["traces"][0].arrays()
    result = {"env": env_id, "env_kwargs": dict(env_kwargs or {}), "seed": seed, "episodes": episodes,
              "rows": rows, "versions": versions()}
    return result, traces


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def _steps(metrics: dict[str, Any]) -> str:
    """Walking steps completed: ``mean / min`` over the episodes (– where not reported)."""
    if "steps_completed" not in metrics:
        return "–"
    return f"{metrics['steps_completed']:.1f} / {metrics['steps_completed_min']}"


def markdown_table(result: dict[str, Any]) -> str:
    """One row per policy: return, fall rate [95 % CI], walking distance and steps completed (walking envs),
    tracking RMS, ZMP margin min / p5, capture-point margin (where reported), largest recoverable push per
    direction (with the push sweep)."""
    rows = result["rows"]
    has = {k: any(k in r["metrics"] for r in rows) for k in ("tracking_rms_deg", "capture_margin_min_mm", "distance_m")}
    dirs = list(rows[0]["push_sweep"]) if rows and "push_sweep" in rows[0] else []
    head = ["policy", "return", "fall rate [95 % CI]"]
    if has["distance_m"]:
        head += ["distance (m)", "steps (mean / min)"]
    if has["tracking_rms_deg"]:
        head.append("tracking RMS (deg)")
    head += ["ZMP margin min (mm)", "ZMP margin p5 (mm)"]
    if has["capture_margin_min_mm"]:
        head += ["CP margin min (mm)", "CP margin p5 (mm)"]
    head += [f"push {d} (N s)" for d in dirs]
    lines = [f"{result['env']}, seed {result['seed']}, {result['episodes']} episodes", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        m = r["metrics"]
        lo, hi = m["fall_rate_ci95"]
        cells = [f"`{r['policy']}`", f"{m['return_mean']:.1f} ± {m['return_std']:.1f}",
                 f"{m['fall_rate']:.2f} [{lo:.2f}, {hi:.2f}]"]
        if has["distance_m"]:
            cells += [_fmt(m.get("distance_m"), 3), _steps(m)]
        if has["tracking_rms_deg"]:
            cells.append(_fmt(m.get("tracking_rms_deg"), 2))
        cells += [_fmt(m["zmp_margin_min_mm"], 1), _fmt(m["zmp_margin_p5_mm"], 1)]
        if has["capture_margin_min_mm"]:
            cells += [_fmt(m.get("capture_margin_min_mm"), 1), _fmt(m.get("capture_margin_p5_mm"), 1)]
        for d in dirs:
            s = r["push_sweep"][d]
            cells.append(_fmt(s["max_recoverable_impulse"], 2) + ("" if s["bracketed"] else " (≥)"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_overlay(traces: dict[str, dict[str, np.ndarray]], path: str | Path, title: str = "") -> Path:
    """First episode of every policy: signed ZMP margin (mm) and tracking error norm (deg) vs time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tracking = any(tr["tracking_error"].size for tr in traces.values())
    fig, axes = plt.subplots(2 if tracking else 1, 1, figsize=(8, 5.5 if tracking else 3), sharex=True, squeeze=False)
    for label, tr in traces.items():
        axes[0, 0].plot(tr["t"], 1000.0 * tr["margin"], lw=1.2, label=label)
        if tracking and tr["tracking_error"].size:
            err = np.degrees(np.linalg.norm(np.atleast_2d(tr["tracking_error"]), axis=1))
            axes[1, 0].plot(tr["t"], err, lw=1.2, label=label)
    axes[0, 0].axhline(0.0, color="k", lw=0.8)
    axes[0, 0].set_ylabel("ZMP margin (mm)")
    axes[0, 0].legend(fontsize=8, loc="lower right")
    if tracking:
        axes[1, 0].set_ylabel("|tracking error| (deg)")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title)
    return save_figure(fig, Path(path))
