"""``biped sweep`` (agents/experiments/sweep.py): spec validation, cell expansion, the durable record and resume (a
killed sweep recomputes none of its recorded cells), the output files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from agents.experiments import sweep as sweep_mod
from biped_envs.config import ConfigError

DIP = "biped_envs/DoublePendulum-v0"
TINY = {"env": DIP, "policies": ["lqr", "zero"], "seeds": 2, "episodes": 1,
        "env_kwargs": {"episode_seconds": 0.1}, "grid": {"push_schedule": [[[0.02, 5.0, 0.0]], [[0.02, 40.0, 0.0]]]}}


def test_spec_validation_cells_and_record(tmp_path):
    """Cheap default-tier check: bad specs name the key; the cells are the product in order; a record line
    cut by a kill is dropped and the rest kept."""
    bad = [({**TINY, "grids": {}}, "unknown key"), ({**TINY, "env": "nope"}, "not registered"),
           ({**TINY, "policies": ["no-such-policy"]}, "not known"), ({**TINY, "seeds": [1, 1]}, "twice"),
           ({**TINY, "random": {"x": [0, 1]}}, "exactly one of grid"),
           ({k: v for k, v in TINY.items() if k != "grid"} | {"random": {"x": [2, 1]}, "samples": 3}, "low <= high"),
           ({**TINY, "episodes": 0}, "episodes")]
    for data, message in bad:
        with pytest.raises(ConfigError, match=message):
            sweep_mod.load_sweep(data)
    spec = sweep_mod.load_sweep(TINY)
    cells = sweep_mod.expand_cells(spec)
    assert len(cells) == 2 * 2 * 2 and [c["index"] for c in cells] == list(range(8))
    assert [(c["policy"], c["kwargs"]["push_schedule"][0][1], c["seed"]) for c in cells[:3]] == \
        [("lqr", 5.0, 0), ("lqr", 5.0, 1), ("lqr", 40.0, 0)]
    assert len({c["id"] for c in cells}) == 8
    random_spec = sweep_mod.load_sweep({k: v for k, v in TINY.items() if k != "grid"} |
                                       {"random": {"reset_noise_deg": [0.0, 2.0]}, "samples": 3})
    points = sweep_mod.kwarg_points(random_spec)
    assert len(points) == 3 and all(0.0 <= p["reset_noise_deg"] <= 2.0 for p in points)
    assert points == sweep_mod.kwarg_points(random_spec)   # seeded
    log = sweep_mod.CellLog(tmp_path / "cells.jsonl")
    log.append({"id": "a", "x": 1})
    log.append({"id": "b", "x": 2})
    log.close()
    with open(tmp_path / "cells.jsonl", "a") as f:
        f.write('{"id": "c", "x"')        # a kill in the middle of a line
    log = sweep_mod.CellLog(tmp_path / "cells.jsonl")
    assert sorted(log.done) == ["a", "b"]
    with pytest.raises(RuntimeError, match="already recorded"):
        log.append({"id": "a"})
    log.close()
    assert (tmp_path / "cells.jsonl").read_text().count("\n") == 2


@pytest.mark.slow
def test_sweep_outputs_and_resume_recomputes_nothing(tmp_path, monkeypatch):
    out = tmp_path / "s"
    results = sweep_mod.sweep(TINY, out, workers=1, progress=False)
    cells = results["cells"]
    assert len(cells) == 8 and all(set(c) >= {"env", "policy", "seed", "kwargs", "metrics"} for c in cells)
    assert json.loads((out / "results.json").read_text())["cells"] == cells
    assert (out / "results.csv").read_text().count("\n") == 9
    assert (out / "fall_rate_vs_push.png").stat().st_size > 0 and (out / "zmp_margin.png").stat().st_size > 0
    # the bigger push topples the uncontrolled pendulum at least as often as the small one
    zero = [c for c in cells if c["policy"] == "zero"]
    assert sum(c["metrics"]["fall_rate"] for c in zero[2:]) >= sum(c["metrics"]["fall_rate"] for c in zero[:2])
    # drop the record of 3 cells: the resumed sweep runs exactly those
    lines = (out / "cells.jsonl").read_text().splitlines()
    (out / "cells.jsonl").write_text("\n".join(lines[:5]) + "\n")
    ran = []
    real = sweep_mod.run_cell
    monkeypatch.setattr(sweep_mod, "run_cell", lambda cell: ran.append(cell["id"]) or real(cell))
    again = sweep_mod.sweep(None, out, workers=1, resume=True, progress=False)
    assert sorted(ran) == sorted(json.loads(line)["id"] for line in lines[5:])
    assert again == results
    with pytest.raises(ValueError, match="already holds a sweep"):
        sweep_mod.sweep(TINY, out, workers=1, progress=False)


@pytest.mark.slow
def test_killed_sweep_resumes_without_recomputing_recorded_cells(tmp_path):
    """SIGKILL the CLI mid-sweep; the resumed sweep runs only the cells missing from the record, each cell is
    recorded once, and the tables equal an uninterrupted sweep's."""
    spec = {**TINY, "seeds": 6, "env_kwargs": {"episode_seconds": 0.4}}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "killed"
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    cmd = [sys.executable, "-m", "agents.cli", "sweep", str(path), "--workers", "1", "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    record = out / "cells.jsonl"
    deadline = time.time() + 240
    while time.time() < deadline and (not record.exists() or record.read_text().count("\n") < 3):
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = record.read_text().count("\n")
    assert 3 <= before < 24, before
    resumed = subprocess.run([sys.executable, "-m", "agents.cli", "sweep", "--resume", str(out), "--workers", "1",
                              "--quiet"], env=env, capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{before} finished before, {24 - before} to run" in resumed.stderr
    ids = [json.loads(line)["id"] for line in record.read_text().splitlines()]
    assert len(ids) == len(set(ids)) == 24
    assert json.loads((out / "run.json").read_text())["cells_run"] == 24 - before
    full = sweep_mod.sweep(spec, tmp_path / "full", workers=1, progress=False)
    assert (tmp_path / "full" / "results.csv").read_text() == (out / "results.csv").read_text()
    assert json.loads((out / "results.json").read_text()) == full
