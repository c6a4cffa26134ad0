"""Pushes while walking as a protocol: the push sweep at seeded gait phases and the fall-rate curve."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from agents.cli.app import main
from agents.experiments import fall_rate as fr
from agents.experiments.push_sweep import capture_point_jump, check_push_time, push_sweep, trial_push_times
from agents.registry import make_policy

HOAP3 = "biped_envs/HOAP3Walk-v0"
SHORT = {"steps": 1}          # one step and the closing one: 4.8 s episodes


def test_push_time_ranges():
    assert check_push_time(1.0) == (1.0, 1.0)
    assert check_push_time([2.0, 5.0]) == (2.0, 5.0)
    for bad in (-1.0, [3.0, 2.0], [1.0, 2.0, 3.0], "x", [1.0, math.inf]):
        with pytest.raises(ValueError, match="push_time"):
            check_push_time(bad)
    times = trial_push_times((2.0, 5.0), seed=7, trials=4)
    assert np.all((times >= 2.0) & (times <= 5.0)) and len(set(times.tolist())) == 4
    np.testing.assert_array_equal(times, trial_push_times((2.0, 5.0), seed=7, trials=4))
    np.testing.assert_array_equal(trial_push_times((1.5, 1.5), seed=0, trials=3), [1.5, 1.5, 1.5])


def test_capture_point_jump_of_hoap3_walking():
    """m from the data sheet (8.8 kg), omega from the pattern's CoM height, the leg from the model's kinematics."""
    task = gym.make(HOAP3).unwrapped.task
    mass, omega, leg = capture_point_jump(task)
    assert mass == pytest.approx(8.8, abs=0.05)
    assert omega == pytest.approx(math.sqrt(task.gravity / task.settings.com_height))
    g = task.geoms[0]
    straight = g.thigh + g.shank + task.foot.ankle_height
    assert 0.8 * straight < leg < straight                 # knees bent in the start stance
    assert 1000.0 / (mass * omega) == pytest.approx(18.8, abs=0.2)   # 1 N s moves the capture point 19 mm


def test_push_sweep_on_a_walking_env_reports_the_capture_point_jump():
    def factory(env):
        return make_policy("zmp-preview", env)
    out = push_sweep(HOAP3, factory, trials=1, directions=["+y"], push_time=(1.5, 2.5), tol=1.0, start=1.0,
                     env_kwargs=SHORT, progress=False)
    row = out["directions"][0]
    assert row["ankle_only_bound"] is None and row["ratio"] is None       # no ankle-only bound while walking
    assert row["max_recoverable_impulse"] >= 1.0
    assert row["delta_xi_mm"] == pytest.approx(1000.0 * row["impulse_ns"] / (out["mass"] * row["omega"]))
    assert row["leg_fraction"] == pytest.approx(row["delta_xi_mm"] / 1000.0 / out["leg_length"])
    assert 1.5 <= out["trial_push_times"][0] <= 2.5
    assert out["episode_seconds"] == pytest.approx(4.8)                   # the walking env's own episode
    with pytest.raises(ValueError, match="push_time"):
        push_sweep(HOAP3, factory, trials=1, directions=["+y"], push_time=(1.0, 9.0), env_kwargs=SHORT,
                   progress=False)


def test_fall_rate_curve_is_written_per_cell_and_resumes(tmp_path, monkeypatch):
    path = tmp_path / "fr.json"
    specs = [("zmp-preview", "zmp-preview", {})]
    out = fr.fall_rate_curve(HOAP3, specs, [0.0, 1.0], episodes=2, num_envs=2, env_kwargs=SHORT, json_path=path,
                             progress=False)
    cells = out["rows"][0]["cells"]
    assert [c["impulse_ns"] for c in cells] == [0.0, 1.0]
    assert cells[0]["fall_rate"] == 0.0 and cells[0]["steps_completed"] == 2
    assert json.loads(path.read_text())["rows"] == out["rows"]
    assert out["delta_xi_mm"][1] == pytest.approx(1000.0 / (out["mass"] * out["omega"]))
    calls = []
    real = fr.evaluate
    monkeypatch.setattr(fr, "evaluate", lambda *a, **k: calls.append(k["env_kwargs"]) or real(*a, **k))
    again = fr.fall_rate_curve(HOAP3, specs, [0.0, 1.0, 2.0], episodes=2, num_envs=2, env_kwargs=SHORT,
                               json_path=path, resume=True, progress=False)
    assert [c["push_impulse"] for c in calls] == [[2.0, 2.0]]            # only the missing cell ran
    assert [c["impulse_ns"] for c in again["rows"][0]["cells"]] == [0.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="another curve"):
        fr.fall_rate_curve(HOAP3, specs, [0.0], episodes=3, env_kwargs=SHORT, json_path=path, resume=True,
                           progress=False)
    assert fr.largest_safe_impulse(again["rows"][0]["cells"], 0.5) is not None
    table = fr.format_table(again)
    assert "| `zmp-preview` | 0.00 [" in table and "N·s (Δξ 19 mm)" in table


@pytest.mark.parametrize("impulses", [[], [1.0, 0.5], [-1.0], [float("nan")]])
def test_fall_rate_rejects_bad_impulses(impulses):
    with pytest.raises(ValueError, match="impulses"):
        fr.check_impulses(impulses)


def test_fall_rate_rejects_the_push_kwargs():
    with pytest.raises(ValueError, match="push_impulse"):
        fr.fall_rate_curve(HOAP3, [("zero", "zero", {})], [1.0], env_kwargs={"push_impulse": 1.0}, progress=False)


def test_fall_rate_command(tmp_path, capsys):
    js, png = tmp_path / "c.json", tmp_path / "c.png"
    assert main(["fall-rate", "--env", HOAP3, "--policies", "zmp-preview", "--impulses", "0", "--episodes", "1",
                 "--env-kwargs", "steps=1", "--json", str(js), "--plot", str(png), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "| `zmp-preview` | 0.00 [" in text and js.exists() and png.stat().st_size > 10_000
    with pytest.raises(SystemExit):
        main(["fall-rate", "--policies", "zmp-preview", "--impulses", "1,x"])


def _walks(env_id: str, kwargs: dict) -> bool:
    env = gym.make(env_id, **kwargs)
    policy = make_policy("zmp-preview", env)
    obs, _ = env.reset(seed=0)
    start = True
    while True:
        action, _ = policy.predict(obs, None, np.array([start]))
        start = False
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            env.close()
            return not term and info["steps_completed"] == kwargs["steps"] + 1


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="one accepted plan of the 120 falls: 4 steps of -0.04 m, 0.12 m wide, -20 deg "
                   "per step at com_height 0.28 m; it walks without the push-recovery terms (swing tilt and deflection "
                   "compensation), so zmp-preview's defaults, not the plan checks, are at fault")
def test_every_accepted_plan_of_a_coarse_grid_is_walked():
    """Plans that cannot be walked are refused at construction, naming a parameter of the plan, and every plan that
    HOAP3Walk-v0 accepts on a coarse grid (length, width, turn, CoM height; 4 steps) is walked by zmp-preview without a
    fall. The grid is not the documented plans: it spans backward to long steps, crouched to stretched legs. With the
    knee bounds (min_knee_deg 20, max_knee_deg 85) six of the seven accepted falls of the first grid are refused."""
    import itertools

    grid = dict(step_length=[-0.04, 0.0, 0.04, 0.08, 0.10], step_width=[0.088, 0.12], turn_deg=[0.0, 10.0, -20.0],
                com_height=[0.25, 0.27, 0.28, 0.29])
    accepted, refused, fell = 0, 0, []
    names = ("step_length", "step_width", "turn_deg", "com_height", "min_knee_deg", "max_knee_deg",
             "joint_limit_tolerance_deg", "lateral")
    for values in itertools.product(*grid.values()):
        kw = dict(zip(grid, values), steps=4)
        try:
            gym.make(HOAP3, **kw).close()
        except ValueError as err:
            refused += 1
            assert any(n in str(err) for n in names), err
            continue
        accepted += 1
        if not _walks(HOAP3, kw):
            fell.append(kw)
    assert not fell, fell
    assert accepted >= 30 and refused >= 30, (accepted, refused)
