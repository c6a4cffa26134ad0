"""``biped sweep``: a grid or random search over env kwargs x policies x seeds, on local processes or Ray.

A sweep file (YAML) names the cells::

    env: biped_envs/TEOBalance-v0
    policies: [balance, zero]          # policy specs as `biped compare` takes them (name[k=v], sb3:RUN_DIR, zoo)
    seeds: [0, 1, 2]                   # or an int n: seeds 0 .. n-1
    episodes: 1                        # episodes per cell, episode i from reset(seed=seed + i)
    env_kwargs: {episode_seconds: 2}   # optional, every cell
    grid:                              # kwarg -> list of values (the cells: their product) ...
      push_schedule: [[[1.0, 4.0, 0.0]], [[1.0, 8.0, 0.0]]]
      randomization: [none, mild]
    # ... or random search: kwarg -> [low, high] (uniform) or {choices: [...]}, `samples` points
    # random: {push_impulse: [2.0, 8.0]}
    # samples: 20
    # random_seed: 0

Cell = (policy, kwargs point, seed), in that nesting order; each is scored by
:func:`agents.evaluate.evaluate` (the metrics of ``biped eval``), so a cell's result depends on nothing but
the cell: the local and the Ray backend give the same tables. The output folder holds:

* ``cells.jsonl``: one line per finished cell, appended and fsync'ed as it finishes (the durable record;
  a line cut by a kill is dropped on resume); ``--resume DIR`` reruns only the cells not in it;
* ``results.json`` (``{"cells": [{"env", "policy", "seed", "kwargs", "metrics", ...}]}``), ``results.csv``
  and ``results.md``, in cell order, written when every cell is done (from ``cells.jsonl``);
* ``fall_rate_vs_push.png`` (fall rate over the push impulse, per policy and other kwargs; when the cells push
  through ``push_schedule`` or ``push_impulse``) and ``zmp_margin.png`` (the distribution of the episodes'
  minimum ZMP margin per policy and push impulse; episodes that lost every foot contact are counted apart);
* ``sweep.yaml`` (the spec, for ``--resume``) and ``run.json`` (backend, workers, wall time: the only
  non-deterministic file).

Backends: ``local`` (default) runs cells on a process pool of ``workers`` processes (in this process for
``workers=1``); ``ray`` submits one Ray task per cell, on a local instance it starts (``ray.init(num_cpus=
workers)``) or on the cluster of ``address`` (``auto`` or ``HOST:PORT``; its nodes need biped-envs installed).
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import yaml

from biped_envs.config import ConfigError

from .plots import save_figure

BACKENDS = ("local", "ray")
SPEC_KEYS = ("env", "policies", "seeds", "episodes", "env_kwargs", "grid", "random", "samples", "random_seed")
#: metrics shown in results.md (all of them go to the CSV / JSON)
TABLE_METRICS = ("fall_rate", "return_mean", "episode_length_mean", "zmp_margin_min_mm", "zmp_margin_p5_mm")


# ------------------------------------------------------------------------------------------- the spec
def _fail(where: str, message: str) -> ConfigError:
    return ConfigError(f"{where}: {message}")


def load_sweep(source: str | os.PathLike | dict[str, Any]) -> dict[str, Any]:
    """Validate a sweep file (or mapping); return the normalized spec (seeds a list, policies checked)."""
    import biped_envs

    from .compare import parse_policy_specs

    if isinstance(source, dict):
        data, where = dict(source), "<sweep>"
    else:
        where = str(source)
        try:
            data = yaml.safe_load(Path(source).read_text())
        except OSError as exc:
            raise ConfigError(f"sweep file {where!r} cannot be read: {exc}") from exc
        except yaml.YAMLError as exc:
            raise ConfigError(f"sweep file {where!r} is not valid YAML: {exc}") from exc
        if not isinstance(data, dict):
            raise _fail(where, "a sweep file must hold a mapping")
    unknown = sorted(set(data) - set(SPEC_KEYS))
    if unknown:
        raise _fail(where, f"unknown key(s) {', '.join(unknown)}; allowed: {', '.join(SPEC_KEYS)}")
    env = data.get("env")
    if env not in biped_envs.ENV_IDS:
        raise _fail(where, f"env={env!r} is not registered; choose one of {', '.join(biped_envs.ENV_IDS)}")
    policies = data.get("policies")
    if not isinstance(policies, list) or not policies or not all(isinstance(p, str) for p in policies):
        raise _fail(where, f"policies={policies!r} must be a non-empty list of policy specs")
    try:
        parse_policy_specs(",".join(policies))
    except ValueError as exc:
        raise _fail(where, str(exc)) from exc
    seeds = data.get("seeds", 1)
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise _fail(where, f"seeds={seeds} must be >= 1 (a count) or a list of ints")
        seeds = list(range(seeds))
    if (not isinstance(seeds, list) or not seeds
            or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)):
        raise _fail(where, f"seeds={seeds!r} must be a count or a non-empty list of ints")
    if len(set(seeds)) != len(seeds):
        raise _fail(where, f"seeds={seeds!r} lists a seed twice")
    episodes = data.get("episodes", 1)
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise _fail(where, f"episodes={episodes!r} must be an int >= 1")
    env_kwargs = data.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise _fail(where, f"env_kwargs={env_kwargs!r} must be a mapping")
    grid, random = data.get("grid"), data.get("random")
    if (grid is None) == (random is None):
        raise _fail(where, "give exactly one of grid (kwarg -> list of values) "
                           "or random (kwarg -> range, with samples)")
    spec = {"env": env, "policies": list(policies), "seeds": seeds, "episodes": episodes, "env_kwargs": env_kwargs}
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            raise _fail(where, "grid must be a non-empty mapping kwarg -> list of values")
        for key, values in grid.items():
            if not isinstance(values, list) or not values:
                raise _fail(where, f"grid.{key}={values!r} must be a non-empty list of values")
            if key in env_kwargs:
                raise _fail(where, f"grid.{key} is also a fixed env_kwargs entry; keep one")
        spec["grid"] = grid
    else:
        if not isinstance(random, dict) or not random:
            raise _fail(where, "random must be a non-empty mapping kwarg -> [low, high] or {choices: [...]}")
        for key, rng in random.items():
            ok_range = (isinstance(rng, list) and len(rng) == 2 and all(isinstance(v, (int, float))
                        and not isinstance(v, bool) for v in rng) and rng[0] <= rng[1])
            ok_choice = isinstance(rng, dict) and set(rng) == {"choices"} and isinstance(rng["choices"], list) \
                and rng["choices"]
            if not (ok_range or ok_choice):
                raise _fail(where, f"random.{key}={rng!r} must be [low, high] (low <= high) or {{choices: [...]}}")
        samples = data.get("samples")
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise _fail(where, f"samples={samples!r} must be an int >= 1 with random")
        random_seed = data.get("random_seed", 0)
        if isinstance(random_seed, bool) or not isinstance(random_seed, int):
            raise _fail(where, f"random_seed={random_seed!r} must be an int")
        spec.update(random=random, samples=samples, random_seed=random_seed)
    return spec


def kwarg_points(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """The kwargs of each point: the grid's product (first key slowest), or ``samples`` random draws from
    ``numpy.random.default_rng(random_seed)`` (key by key in file order, a uniform float or a choice)."""
    if "grid" in spec:
        keys = list(spec["grid"])
        return [dict(zip(keys, values)) for values in itertools.product(*(spec["grid"][k] for k in keys))]
    rng = np.random.default_rng(spec["random_seed"])
    points = []
    for _ in range(spec["samples"]):
        point = {}
        for key, r in spec["random"].items():
            if isinstance(r, dict):
                point[key] = r["choices"][int(rng.integers(len(r["choices"])))]
            else:
                point[key] = float(rng.uniform(r[0], r[1]))
        points.append(point)
    return points


def cell_key(cell: dict[str, Any]) -> str:
    """A stable id of a cell's inputs (env, policy, seed, episodes, kwargs)."""
    text = json.dumps({k: cell[k] for k in ("env", "policy", "seed", "episodes", "kwargs")}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def expand_cells(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """Every cell of the sweep in order: policies, then kwargs points, then seeds."""
    cells = []
    for policy, point, seed in itertools.product(spec["policies"], kwarg_points(spec), spec["seeds"]):
        cell = {"index": len(cells), "env": spec["env"], "policy": policy, "seed": seed,
                "episodes": spec["episodes"], "kwargs": {**spec["env_kwargs"], **point}, "swept": sorted(point)}
        cell["id"] = cell_key(cell)
        cells.append(cell)
    if len({c["id"] for c in cells}) != len(cells):
        raise ConfigError("the sweep names the same cell twice (repeated grid values?)")
    return cells


# ------------------------------------------------------------------------------------------- one cell
def run_cell(cell: dict[str, Any]) -> dict[str, Any]:
    """Score one cell with :func:`agents.evaluate.evaluate` (all its episodes in one vector-env wave); return
    ``{"id", "index", "env", "policy", "seed", "kwargs", "metrics", "zmp_margin_min_mm_episodes"}``."""
    from ..evaluate import evaluate
    from ..registry import make_policy
    from .compare import parse_policy_specs

    (_, name, policy_kwargs), = parse_policy_specs(cell["policy"])
    out = evaluate(cell["env"], lambda env: make_policy(name, env, **policy_kwargs), cell["episodes"],
                   seed=cell["seed"], num_envs=cell["episodes"], env_kwargs=cell["kwargs"], progress=False,
                   trace_episodes=0)
    result = out["result"]
    if result.get("interrupted"):
        raise KeyboardInterrupt
    return {"id": cell["id"], "index": cell["index"], "env": cell["env"], "policy": cell["policy"],
            "seed": cell["seed"], "kwargs": cell["kwargs"], "metrics": result["metrics"],
            "zmp_margin_min_mm_episodes": [e["zmp_margin_min_mm"] for e in result["per_episode"]]}


def _worker_init() -> None:
    """One thread per worker process (the pool supplies the parallelism); on Linux the worker is sent SIGTERM
    when the sweep process dies (``prctl(PR_SET_PDEATHSIG)``), so a killed sweep leaves no orphans."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGTERM))   # PR_SET_PDEATHSIG = 1
        except OSError:  # pragma: no cover
            pass
    try:
        import torch
        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


# ------------------------------------------------------------------------------------------- the record
class CellLog:
    """``cells.jsonl``: finished cells, one JSON line each, appended and fsync'ed as they finish."""

    def __init__(self, path: Path):
        self.path = path
        self.done: dict[str, dict[str, Any]] = {}
        if path.exists():
            raw = path.read_bytes()
            keep = raw[:raw.rfind(b"\n") + 1]   # a line cut by a kill has no newline: drop it
            if len(keep) != len(raw):
                path.write_bytes(keep)
            for line in keep.decode().splitlines():
                if line.strip():
                    record = json.loads(line)
                    self.done[record["id"]] = record
        self._file = open(path, "a", encoding="utf-8")

    def append(self, record: dict[str, Any]) -> None:
        if record["id"] in self.done:
            raise RuntimeError(f"cell {record['id']} is already recorded")
        self._file.write(json.dumps(record, sort_keys=True) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.done[record["id"]] = record

    def close(self) -> None:
        self._file.close()


# ------------------------------------------------------------------------------------------- backends
def _run_local(cells: Sequence[dict[str, Any]], workers: int, on_done: Callable[[dict[str, Any]], None]) -> None:
    if workers <= 1:
        for cell in cells:
            on_done(run_cell(cell))
        return
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"), initializer=_worker_init)
    try:
        pending = {pool.submit(run_cell, cell) for cell in cells}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                on_done(future.result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_ray(cells: Sequence[dict[str, Any]], workers: int, address: str | None,
             on_done: Callable[[dict[str, Any]], None]) -> None:
    try:
        import ray
    except ImportError as exc:
        raise RuntimeError("--backend ray needs Ray: pip install -e '.[ray]'") from exc
    started = not ray.is_initialized()
    if started:
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
        else:
            ray.init(address=address, log_to_driver=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(run_cell)
    refs = [remote.remote(cell) for cell in cells]
    try:
        while refs:
            finished, refs = ray.wait(refs, num_returns=1)
            for ref in finished:
                on_done(ray.get(ref))
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def sweep(spec_source: str | os.PathLike | dict[str, Any] | None, out: str | os.PathLike, backend: str = "local",
          workers: int | None = None, address: str | None = None, resume: bool = False,
          progress: bool = True) -> dict[str, Any]:
    """Run (or, with ``resume``, finish) the sweep into folder ``out``; return the results mapping.

    ``resume``: the spec is ``out/sweep.yaml`` (a ``spec_source`` given as well must match it) and only the
    cells missing from ``out/cells.jsonl`` run. Raises ``KeyboardInterrupt`` after recording the cells that
    finished (the sweep continues with ``resume``).
    """
    from tqdm import tqdm

    if backend not in BACKENDS:
        raise ValueError(f"backend={backend!r} is not allowed; choose one of {', '.join(BACKENDS)}")
    out = Path(out)
    saved = out / "sweep.yaml"
    if resume:
        if not saved.is_file():
            raise ValueError(f"--resume {str(out)!r}: no sweep.yaml there (not a sweep folder)")
        spec = load_sweep(saved)
        if spec_source is not None and load_sweep(spec_source) != spec:
            raise ValueError(f"the sweep file differs from the one {str(out)!r} was started with ({saved})")
    else:
        if spec_source is None:
            raise ValueError("a sweep file is needed (or --resume DIR)")
        spec = load_sweep(spec_source)
        if (out / "cells.jsonl").exists():
            raise ValueError(f"{str(out)!r} already holds a sweep; continue it with --resume {out}")
        out.mkdir(parents=True, exist_ok=True)
        saved.write_text(yaml.safe_dump(spec, sort_keys=False))
    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"workers={workers} must be >= 1")
    cells = expand_cells(spec)
    log = CellLog(out / "cells.jsonl")
    todo = [c for c in cells if c["id"] not in log.done]
    print(f"{len(cells)} cells: {len(cells) - len(todo)} finished before, {len(todo)} to run "
          f"({backend} backend, {workers} workers)", file=sys.stderr)
    bar = tqdm(total=len(cells), initial=len(cells) - len(todo), desc="sweep", unit="cell", disable=not progress,
               file=sys.stderr)

    def on_done(record: dict[str, Any]) -> None:
        log.append(record)
        bar.update(1)

    t0 = time.perf_counter()
    try:
        if backend == "local":
            _run_local(todo, workers, on_done)
        else:
            _run_ray(todo, workers, address, on_done)
    except KeyboardInterrupt:
        bar.close()
        log.close()
        print(f"interrupted: {len(log.done)} of {len(cells)} cells recorded; continue with "
              f"biped sweep --resume {out}", file=sys.stderr)
        raise
    bar.close()
    log.close()
    wall = time.perf_counter() - t0
    results = {"cells": [_public(log.done[c["id"]]) for c in cells]}
    write_results(out, spec, cells, results)
    (out / "run.json").write_text(json.dumps({"backend": backend, "workers": workers, "address": address,
                                              "cells_run": len(todo), "cells": len(cells),
                                              "wall_seconds": round(wall, 3)}, indent=2))
    return results


def _public(record: dict[str, Any]) -> dict[str, Any]:
    return {k: record[k] for k in ("env", "policy", "seed", "kwargs", "metrics", "zmp_margin_min_mm_episodes")}


# ------------------------------------------------------------------------------------------- outputs
def _text(value: Any) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict, tuple)):
        return json.dumps(value, sort_keys=True)
    return str(value)


def write_results(out: Path, spec: dict[str, Any], cells: Sequence[dict[str, Any]], results: dict[str, Any]) -> None:
    """results.json / .csv / .md and the plots (deterministic given the cells' results)."""
    (out / "results.json").write_text(json.dumps(results, indent=2, sort_keys=True))
    swept = cells[0]["swept"] if cells else []
    metric_keys = sorted({k for c in results["cells"] for k in c["metrics"]})
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["env", "policy", "seed", *swept, "kwargs", *metric_keys])
    for c in results["cells"]:
        writer.writerow([c["env"], c["policy"], c["seed"], *(_text(c["kwargs"].get(k)) for k in swept),
                         _text(c["kwargs"]), *(_text(c["metrics"].get(k, "")) for k in metric_keys)])
    (out / "results.csv").write_text(buf.getvalue())
    lines = [f"# Sweep: {spec['env']}", "",
             f"{len(cells)} cells: {len(spec['policies'])} policies x {len(kwarg_points(spec))} kwargs points x "
             f"{len(spec['seeds'])} seeds, {spec['episodes']} episode(s) each; fixed env kwargs "
             f"`{json.dumps(spec['env_kwargs'], sort_keys=True)}`.", "", "## Summary (over seeds)", "",
             "| policy | " + " | ".join(swept) + " | episodes | fall rate | ZMP margin min (mm) |",
             "|---" * (len(swept) + 4) + "|"]
    for (policy, point), group in _groups(results["cells"], swept):
        falls = sum(c["metrics"]["fall_rate"] * len(c["zmp_margin_min_mm_episodes"]) for c in group)
        n = sum(len(c["zmp_margin_min_mm_episodes"]) for c in group)
        margin = min(c["metrics"]["zmp_margin_min_mm"] for c in group)
        lines.append(f"| {policy} | " + " | ".join(_short(v) for v in point) +
                     f" | {n} | {falls / n:.2f} | {margin:.1f} |")
    lines += ["", "## Cells", "", "| policy | seed | " + " | ".join(swept) + " | " + " | ".join(TABLE_METRICS) + " |",
              "|---" * (len(swept) + len(TABLE_METRICS) + 2) + "|"]
    for c in results["cells"]:
        lines.append(f"| {c['policy']} | {c['seed']} | " + " | ".join(_short(c["kwargs"].get(k)) for k in swept) +
                     " | " + " | ".join(f"{c['metrics'].get(k, float('nan')):.4g}" for k in TABLE_METRICS) + " |")
    (out / "results.md").write_text("\n".join(lines) + "\n")
    plot_sweep(out, results["cells"], swept)


def _short(value: Any) -> str:
    return _text(value).replace("|", "/")


def _groups(cells: Sequence[dict[str, Any]], swept: Sequence[str]) -> list[tuple[tuple[str, tuple], list[dict]]]:
    """Cells grouped by (policy, swept kwargs values), in first-appearance order."""
    groups: dict[tuple[str, str], tuple[tuple[str, tuple], list[dict]]] = {}
    for c in cells:
        point = tuple(c["kwargs"].get(k) for k in swept)
        key = (c["policy"], json.dumps(point, sort_keys=True))
        groups.setdefault(key, ((c["policy"], point), []))[1].append(c)
    return list(groups.values())


def push_impulse_of(kwargs: dict[str, Any]) -> float | None:
    """The push impulse (N s) of a cell's kwargs: the summed magnitude of a ``push_schedule``'s pushes, or the
    (mean of the) ``push_impulse`` range; None without either."""
    if "push_schedule" in kwargs:
        sched = np.asarray(kwargs["push_schedule"], dtype=float).reshape(-1, 3)
        return float(np.hypot(sched[:, 1], sched[:, 2]).sum())
    if "push_impulse" in kwargs:
        return float(np.mean(kwargs["push_impulse"]))
    return None


def plot_sweep(out: Path, cells: Sequence[dict[str, Any]], swept: Sequence[str]) -> list[Path]:
    """fall_rate_vs_push.png (when the cells push) and zmp_margin.png; return the paths written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..evaluate import wilson_interval

    written = []
    push_key = next((k for k in ("push_schedule", "push_impulse") if k in swept), None)
    if push_key is not None:
        others = [k for k in swept if k != push_key]
        series: dict[str, dict[float, list[int]]] = {}
        for c in cells:
            label = c["policy"] + "".join(f", {k}={_short(c['kwargs'].get(k))}" for k in others)
            x = push_impulse_of(c["kwargs"])
            n = len(c["zmp_margin_min_mm_episodes"])
            falls = int(round(c["metrics"]["fall_rate"] * n))
            tally = series.setdefault(label, {}).setdefault(x, [0, 0])
            tally[0] += falls
            tally[1] += n
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for label, points in series.items():
            xs = sorted(points)
            rate = [points[x][0] / points[x][1] for x in xs]
            ci = np.array([wilson_interval(*points[x]) for x in xs])
            line, = ax.plot(xs, rate, marker="o", label=label)
            ax.fill_between(xs, ci[:, 0], ci[:, 1], color=line.get_color(), alpha=0.15)
        ax.set_xlabel("push impulse (N s)")
        ax.set_ylabel("fall rate (95 % Wilson band)")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{cells[0]['env']}: fall rate vs push impulse")
        path = save_figure(fig, out / "fall_rate_vs_push.png", dpi=120)
        written.append(path)
    from biped_envs.physics import NO_SUPPORT_MARGIN

    # per policy and push impulse (when pushed): the episodes' minimum margins; an episode that lost every
    # foot contact (margin NO_SUPPORT_MARGIN) is counted, not drawn
    no_support = 1000.0 * NO_SUPPORT_MARGIN
    groups: dict[str, list[float]] = {}
    lost: dict[str, int] = {}
    for c in cells:
        x = push_impulse_of(c["kwargs"]) if push_key is not None else None
        # one violin per policy and grid point: the push impulse, and any other swept kwarg by value
        point = [f"{k}={c['kwargs'][k]}" for k in swept if k != push_key and k in c["kwargs"]]
        label = "\n".join([c["policy"], *point] + ([] if x is None else [f"{x:g} N s"]))
        for m in c["zmp_margin_min_mm_episodes"]:
            if m <= no_support + 1e-9:
                lost[label] = lost.get(label, 0) + 1
            else:
                groups.setdefault(label, []).append(m)
            groups.setdefault(label, groups.get(label, []))
    labels = list(groups)
    fig, ax = plt.subplots(figsize=(min(16.0, max(5.0, 0.75 * len(labels) + 2)), 4.6))
    drawn = [i for i, k in enumerate(labels) if groups[k]]
    if drawn:
        ax.violinplot([groups[labels[i]] for i in drawn], positions=[i + 1 for i in drawn], showmedians=True)
    top = ax.get_ylim()[1]
    for i, k in enumerate(labels):
        if lost.get(k):
            ax.text(i + 1, top, f"{lost[k]} no\nsupport", ha="center", va="top", fontsize=7, color="C3")
    ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7, rotation=90 if len(labels) > 8 else 0)
    ax.axhline(0.0, color="k", lw=0.8, ls="--")
    ax.set_ylabel("episode minimum ZMP margin (mm)")
    ax.set_title(f"{cells[0]['env'].split('/')[-1]}: ZMP margin distribution ({sum(map(len, groups.values()))} "
                 f"episodes)\nred: episodes that lost all foot contact", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    path = save_figure(fig, out / "zmp_margin.png", dpi=120)
    written.append(path)
    return written
