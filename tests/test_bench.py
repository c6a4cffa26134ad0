"""agents/experiments/bench.py: result structure, ratios, JSON round trip, validation. No timing assertions."""

from __future__ import annotations

import json
import math

import pytest

from agents.experiments import bench
from agents.experiments.bench import MODES, REFERENCE_MODE, format_table, load_settings, run_bench

ENV = "biped_envs/AnklePrototype-v0"


@pytest.fixture(scope="module")
def tiny() -> dict:
    return run_bench(ENV, [1, 4], steps=30, warmup=3, repeats=2,
                     modes=("single", "physics1", "sync", "native", "physics", "physics_step"), progress=False)


def _by_key(result: dict) -> dict:
    return {(r["mode"], r["num_envs"]): r for r in result["results"]}


def test_structure(tiny):
    assert tiny["env"] == ENV
    assert tiny["env_kwargs"] == {}
    assert tiny["interrupted"] is False
    for key in ("platform", "processor", "cpu_count", "cpu_usable", "python", "loadavg_start", "loadavg_end"):
        assert key in tiny["machine"]
    assert tiny["machine"]["cpu_count"] >= 1
    assert set(tiny["versions"]) == {"biped_envs", "mujoco", "gymnasium", "numpy"}
    import mujoco
    assert tiny["versions"]["mujoco"] == mujoco.__version__
    assert tiny["settings"]["steps"] == 30 and tiny["settings"]["repeats"] == 2
    assert tiny["settings"]["warmup"] == 3
    assert tiny["settings"]["modes"] == ["single", "physics1", "sync", "native", "physics", "physics_step"]

    got = _by_key(tiny)
    expected = ({("single", 1), ("physics1", 1)}
                | {(m, n) for m in ("sync", "native", "physics", "physics_step") for n in (1, 4)})
    assert expected <= set(got)
    assert not any(r["mode"] in ("single", "physics1") and r["num_envs"] != 1 for r in tiny["results"])
    for r in tiny["results"]:
        rates = r["runs_steps_per_s"]
        assert len(r["seconds"]) == 2 == len(rates)
        assert all(s > 0 for s in r["seconds"])
        # best and median are computed from the two timed runs
        assert r["steps_per_s"] == max(rates)
        assert r["median_steps_per_s"] == pytest.approx((rates[0] + rates[1]) / 2)
        assert r["steps_per_s"] == pytest.approx(r["env_steps_per_run"] / min(r["seconds"]))
        assert math.isfinite(r["steps_per_s"])
    assert got[("native", 4)]["env_steps_per_run"] == 4 * 30
    for mode in ("physics", "physics_step"):
        phys = got[(mode, 4)]
        assert phys["state_finite"] and phys["physics_steps_per_row"] % phys["frame_skip"] == 0
        assert phys["nthread"] == got[("native", 4)]["nthread"]      # the native env's own configuration
        assert phys["env_steps_per_run"] == 4 * phys["physics_steps_per_row"] // phys["frame_skip"]
    assert got[("physics_step", 4)]["physics_steps_per_row"] == 30 * got[("physics_step", 4)]["frame_skip"]
    assert got[("physics", 4)]["chunk"] % got[("physics", 4)]["frame_skip"] == 0
    assert got[("physics1", 1)]["nthread"] == 0

    # the reference is either measured or skipped with a note
    if (REFERENCE_MODE, 1) not in got:
        assert any("InvertedDoublePendulum" in note for note in tiny["notes"])


def test_ratios_pair_the_right_entries(monkeypatch):
    """Ratios come from independently measured entries: give each (mode, N) a distinct prime
    rate and check every ratio is the quotient of the intended pair (and nothing else)."""
    primes = iter([2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47])
    rates: dict = {}

    def fake(env_id, env_kwargs, mode, n, steps, warmup, repeats, chunk, seed, notes):
        rates[(mode, n)] = float(next(primes))
        return bench._summary(mode, n, int(rates[(mode, n)] * 1000), [1000.0] * repeats)

    monkeypatch.setattr(bench, "_measure", fake)
    result = run_bench(ENV, [1, 8], steps=1, warmup=0, repeats=1, modes=MODES, progress=False)
    ratios = {r["num_envs"]: r for r in result["ratios"]}
    assert set(ratios) == {1, 8}
    pairs = {"native_over_sync": "sync", "native_over_async": "async", "native_over_physics": "physics",
             "native_over_physics_step": "physics_step"}
    for n in (1, 8):
        for key, other in pairs.items():
            assert ratios[n][key] == rates[("native", n)] / rates[(other, n)]
    assert ratios[1]["single_over_reference"] == rates[("single", 1)] / rates[(REFERENCE_MODE, 1)]
    assert ratios[1]["single_over_physics1"] == rates[("single", 1)] / rates[("physics1", 1)]
    assert ratios[1]["single_over_native"] == rates[("single", 1)] / rates[("native", 1)]
    assert set(ratios[8]) == {"num_envs"} | set(pairs)
    # every measured (mode, N) is in the results exactly once, in the planned order
    assert [(r["mode"], r["num_envs"]) for r in result["results"]] == list(rates)


def test_cli_bench_help_shows_every_default():
    from agents.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices["bench"]
    for action in sub._actions:
        if action.dest == "help":
            continue
        assert action.help and "default" in sub._get_formatter()._expand_help(action), action.dest


def test_json_round_trip_and_table(tiny):
    text = json.dumps(tiny, indent=2)
    assert json.loads(text) == tiny
    table = format_table(tiny)
    assert ENV in table and "mujoco" in table and "native/sync" in table and "native/physics" in table
    for mode in ("single", "physics1", "sync", "native", "physics", "physics_step"):
        assert mode in table
    assert "native/physics_step" in table and "single/physics1" in table


def test_async_tiny():
    result = run_bench("biped_envs/DoublePendulum-v0", [2], steps=20, warmup=2, repeats=1,
                       modes=("async", "native"), progress=False)
    got = _by_key(result)
    assert got[("async", 2)]["steps_per_s"] > 0
    assert "native_over_async" in result["ratios"][0]
    json.dumps(result)


def test_env_kwargs_recorded():
    result = run_bench("biped_envs/DoublePendulum-v0", [2], steps=10, warmup=0, repeats=1,
                       modes=("native", "physics"), env_kwargs={"task": "balance"}, progress=False)
    assert result["env_kwargs"] == {"task": "balance"}
    assert {r["mode"] for r in result["results"]} == {"native", "physics"}
    assert "kwargs=" in format_table(result)


def test_default_settings_file():
    settings = load_settings()
    assert set(settings) == set(bench.SETTING_KEYS)
    assert settings["steps"] >= 1 and settings["repeats"] >= 1 and settings["warmup"] >= 0


def test_unknown_env_id_lists_registered():
    with pytest.raises(ValueError, match="biped_envs/AnklePrototype-v0") as info:
        run_bench("biped_envs/Nope-v0", [1], progress=False)
    assert "biped_envs/DoublePendulum-v0" in str(info.value)
    with pytest.raises(ValueError, match="registered"):
        run_bench("CartPole-v1", [1], progress=False)


@pytest.mark.parametrize("bad", [[0], [-2], [1.5], [True], ["4"], [], None])
def test_bad_num_envs(bad):
    with pytest.raises(ValueError, match="num_envs"):
        run_bench(ENV, bad, progress=False)


def test_unknown_mode_lists_allowed():
    with pytest.raises(ValueError, match="warp") as info:
        run_bench(ENV, [1], modes=("native", "warp"), progress=False)
    for mode in MODES:
        assert mode in str(info.value)


@pytest.mark.parametrize("kwargs", [{"steps": 0}, {"repeats": 0}, {"warmup": -1}, {"steps": 2.5}])
def test_bad_settings(kwargs):
    with pytest.raises(ValueError):
        run_bench(ENV, [1], progress=False, **kwargs)


def test_interrupt_returns_partial(monkeypatch):
    calls = []
    real = bench._bench_vector

    def interrupt_second(*args, **kwargs):
        calls.append(args[1])
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(bench, "_bench_vector", interrupt_second)
    result = run_bench(ENV, [1, 2], steps=10, warmup=0, repeats=1, modes=("native", "sync"), progress=False)
    assert result["interrupted"] is True
    assert [(r["mode"], r["num_envs"]) for r in result["results"]] == [("native", 1)]
    assert "INTERRUPTED" in format_table(result)
    json.dumps(result)


def test_gait_modes_report_pattern_generator_timings():
    """preview_tick / pattern_tick on a walking env: positive timings with the per-axis / per-row keys,
    consistent with the best run; a non-walking env skips them with a note."""
    result = run_bench("biped_envs/HOAP3Walk-v0", [1, 2], steps=3, warmup=1, repeats=1, env_kwargs={"steps": 2},
                       modes=bench.GAIT_MODES, progress=False)
    got = _by_key(result)
    assert set(got) == {(m, n) for m in bench.GAIT_MODES for n in (1, 2)}
    for (mode, n), r in got.items():
        assert r["us_per_tick"] > 0 and r["n_preview"] == 75          # 0.75 s of preview at 10 ms
        assert r["us_per_tick"] == pytest.approx(1e6 * min(r["seconds"]) / 3)
        if mode == "preview_tick":
            assert r["axes"] == 2 * n and r["us_per_axis"] == pytest.approx(r["us_per_tick"] / (2 * n))
        else:
            assert r["us_per_row"] == pytest.approx(r["us_per_tick"] / n) and r["joints"] == 12
    assert "us/axis" in format_table(result) and "us/row" in format_table(result)
    json.dumps(result)
    other = run_bench(ENV, [1], steps=2, warmup=0, repeats=1, modes=("preview_tick",), progress=False)
    assert other["results"] == [] and any("not a walking env" in note for note in other["notes"])
