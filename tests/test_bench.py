"""agents/bench.py: result structure, ratios, JSON round trip, validation. No timing assertions."""

from __future__ import annotations

import json
import math

import pytest

from agents import bench
from agents.bench import MODES, REFERENCE_MODE, format_table, load_settings, run_bench

ENV = "biped_envs/AnklePrototype-v0"


@pytest.fixture(scope="module")
def tiny() -> dict:
    return run_bench(ENV, [1, 4], steps=50, warmup=5, repeats=1,
                     modes=("single", "sync", "native", "physics"), progress=False)


def _by_key(result: dict) -> dict:
    return {(r["mode"], r["num_envs"]): r for r in result["results"]}


def test_structure(tiny):
    assert tiny["env"] == ENV
    assert tiny["env_kwargs"] == {}
    assert tiny["interrupted"] is False
    for key in ("platform", "processor", "cpu_count", "python"):
        assert key in tiny["machine"]
    assert set(tiny["versions"]) == {"biped_envs", "mujoco", "gymnasium", "numpy"}
    assert tiny["versions"]["mujoco"]
    assert tiny["settings"]["steps"] == 50 and tiny["settings"]["repeats"] == 1
    assert tiny["settings"]["warmup"] == 5

    got = _by_key(tiny)
    expected = {("single", 1)} | {(m, n) for m in ("sync", "native", "physics") for n in (1, 4)}
    assert expected <= set(got)
    assert not any(r["mode"] == "single" and r["num_envs"] != 1 for r in tiny["results"])
    for r in tiny["results"]:
        assert r["steps_per_s"] > 0 and math.isfinite(r["steps_per_s"])
        assert r["median_steps_per_s"] <= r["steps_per_s"]
        assert len(r["seconds"]) == 1
    assert got[("native", 4)]["env_steps_per_run"] == 4 * 50
    phys = got[("physics", 4)]
    assert phys["state_finite"] and phys["physics_steps_per_row"] % phys["frame_skip"] == 0
    assert phys["nthread"] == got[("native", 4)]["nthread"]

    # the reference is either measured or skipped with a note
    if (REFERENCE_MODE, 1) not in got:
        assert any("InvertedDoublePendulum" in note for note in tiny["notes"])


def test_ratios(tiny):
    got = _by_key(tiny)
    ratios = {r["num_envs"]: r for r in tiny["ratios"]}
    assert set(ratios) == {1, 4}
    for n in (1, 4):
        native = got[("native", n)]["steps_per_s"]
        assert ratios[n]["native_over_sync"] == pytest.approx(native / got[("sync", n)]["steps_per_s"])
        assert ratios[n]["native_over_physics"] == pytest.approx(native / got[("physics", n)]["steps_per_s"])
    if (REFERENCE_MODE, 1) in got:
        assert ratios[1]["single_over_reference"] == pytest.approx(
            got[("single", 1)]["steps_per_s"] / got[(REFERENCE_MODE, 1)]["steps_per_s"])


def test_json_round_trip_and_table(tiny):
    text = json.dumps(tiny, indent=2)
    assert json.loads(text) == tiny
    table = format_table(tiny)
    assert ENV in table and "mujoco" in table and "native/sync" in table and "native/physics" in table
    for mode in ("single", "sync", "native", "physics"):
        assert mode in table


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
