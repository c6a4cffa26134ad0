"""TEO balance: fall detection (contact sensors), sole sensors, deterministic pushes, the capture-point
balance controller (agents/controllers/balance.py) and the push-recovery sweep (agents/experiments/push_sweep.py)."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import yaml

import biped_envs
from agents.controllers.balance import BalanceGains, BalancePolicy
from agents.controllers.common import policy_settings
from agents.evaluate import evaluate
from agents.registry import make_policy
from agents.experiments.push_sweep import ankle_only_bounds, push_sweep, sweepable_envs
from biped_envs.core import BatchCore
from biped_envs.tasks.teo_balance import TEOBalanceTask

ENV_ID = "biped_envs/TEOBalance-v0"


def _config(tmp_path, **changes):
    from importlib import resources
    data = yaml.safe_load(resources.files("biped_envs.configs").joinpath("envs/teo_balance.yaml").read_text())
    data.update(changes)
    path = tmp_path / "teo.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


# ----------------------------------------------------------------------------------------------- model/task
def test_fall_contact_sensors_and_sole_sensors():
    task = TEOBalanceTask()
    assert set(task.fall_contact_sensors) == {f"{b}_floor_contact" for b in (
        "pelvis", "upper_body", "right_thigh", "right_shank", "left_thigh", "left_shank")}
    assert "upper_body_floor_contact" not in TEOBalanceTask(upper_body="none").fall_contact_sensors
    m = task.model
    d = mujoco.MjData(m)
    d.qpos[:] = task.standing_qpos
    mujoco.mj_forward(m, d)
    flags = task.fall_flags(d.sensordata[None])
    assert not any(v[0] for v in flags.values())
    # the sole frames come from the framepos/framexaxis sensors and equal the kinematic chain's
    assert task._sole_sensors is not None
    rng = np.random.default_rng(1)
    d.qpos[7:] += rng.uniform(-0.2, 0.2, m.nq - 7)
    mujoco.mj_forward(m, d)
    centres, yaw = task.sole_frames(d.sensordata[None])
    pos, quat = d.sensordata[None, task._pelvis_pos], d.sensordata[None, task._pelvis_quat]
    from biped_envs.tasks.teo_balance import _quat_to_mat
    for i, chain in enumerate(task._chains):
        p, r = chain(d.sensordata[None], pos, _quat_to_mat(quat))
        np.testing.assert_allclose(centres[0, i], p[0], atol=1e-12)
        assert abs(yaw[0, i] - math.atan2(r[0, 1, 0], r[0, 0, 0])) < 1e-12
    # pelvis sunk into the floor: contact (and height) fall
    d.qpos[:] = task.standing_qpos
    d.qpos[2] = -0.01
    mujoco.mj_forward(m, d)
    flags = task.fall_flags(d.sensordata[None])
    assert flags["fall_contact"][0] and flags["fall_height"][0]


def test_contact_alone_terminates(tmp_path):
    """With the height and tilt criteria disabled, a knock-down ends by non-foot floor contact."""
    cfg = _config(tmp_path, fall_height_fraction=0.0, fall_tilt_deg=180.0)
    env = gym.make(ENV_ID, config=cfg, push_schedule=[0.2, -150.0, 0.0], episode_seconds=5.0)
    task = env.unwrapped.task
    env.reset(seed=0)
    a = task.nominal_action.astype(np.float32)
    for _ in range(task.max_steps):
        _, _, terminated, _, info = env.step(a)
        if terminated:
            break
    assert terminated and info["fallen"] and info["fall_contact"]
    assert not info["fall_height"] and not info["fall_tilt"]
    env.close()


def test_push_schedule_delivers_exact_impulse():
    env = gym.make(ENV_ID, push_schedule=[[0.5, 6.0, -3.0], [0.2, 0.0, 2.0]], episode_seconds=1.0)
    task = env.unwrapped.task
    np.testing.assert_array_equal(task.push_schedule, [[0.2, 0.0, 2.0], [0.5, 6.0, -3.0]])
    env.reset(seed=0)
    a = task.nominal_action.astype(np.float32)
    total = np.zeros(3)
    starts = []
    prev = np.zeros(3)
    for k in range(task.max_steps):
        env.step(a)
        f = env.unwrapped.core.sim.xfrc[0, task.push_body, :3].copy()   # the force of the step from k dt
        if np.any(f) and not np.any(prev):
            starts.append(round(k * task.dt, 6))
        total += f * task.dt
        prev = f
    np.testing.assert_allclose(total, [6.0, -1.0, 0.0], atol=1e-9)
    assert starts == [0.2, 0.5]
    env.close()


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"push_schedule": [1.0, 2.0]}, ValueError, "triple"),
    ({"push_schedule": [[-1.0, 2.0, 0.0]]}, ValueError, "push_schedule time"),
    ({"push_schedule": [[1.0, float("nan"), 0.0]]}, ValueError, "impulse_x"),
    ({"push_schedule": "1,2,3"}, TypeError, "push_schedule"),
    ({"push_schedule": [1.0, 2.0, 0.0], "pushes": True}, ValueError, "exclude each other"),
])
def test_push_schedule_bad_input(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        TEOBalanceTask(**kwargs)


def test_set_push_schedule_per_row():
    venv = gym.make_vec(ENV_ID, num_envs=2, push_schedule=[], episode_seconds=0.5)
    task = venv.unwrapped.task
    core = venv.unwrapped.core
    core.set_push_schedule(1, [0.1, 0.0, 4.0])
    with pytest.raises(ValueError, match="rows"):
        core.set_push_schedule(5, [0.1, 0.0, 4.0])
    with pytest.raises(ValueError, match="needs a task built with push_schedule"):
        BatchCore(TEOBalanceTask(), 1).set_push_schedule(0, [])
    venv.reset(seed=0)
    total = np.zeros((2, 3))
    a = np.tile(task.nominal_action, (2, 1)).astype(np.float32)
    for _ in range(20):
        venv.step(a)
        total += venv.unwrapped.core.sim.xfrc[:, task.push_body, :3] * task.dt
    np.testing.assert_allclose(total, [[0, 0, 0], [0, 4.0, 0]], atol=1e-9)
    venv.close()


def test_default_push_range_below_ankle_bound():
    task = TEOBalanceTask(pushes=True)
    bounds = ankle_only_bounds(task)
    assert bounds["-x"]["d"] < bounds["+x"]["d"] and bounds["+y"]["d"] > 0.19
    jmin = min(b["j_max"] for b in bounds.values())
    assert task.settings.push.impulse[1] <= 0.6 * jmin
    b = bounds["+x"]
    assert abs(b["j_max"] - b["mass"] * math.sqrt(9.81 / b["z_c"]) * b["d"]) < 1e-9
    assert abs(b["mass"] - 55.9) < 1e-3


# ----------------------------------------------------------------------------------------------- controller
def test_balance_gains_and_batches():
    with pytest.raises(TypeError, match="bogus"):
        policy_settings(BalanceGains, "balance.yaml", {"bogus": 1.0}, "balance")
    with pytest.raises(ValueError, match="k_xi"):
        policy_settings(BalanceGains, "balance.yaml", {"k_xi": -1.0}, "balance")
    venv = gym.make_vec(ENV_ID, num_envs=3)
    pol = make_policy("balance", venv, k_xi=2.0)
    assert isinstance(pol, BalancePolicy) and pol.gains["k_xi"] == 2.0
    obs, _ = venv.reset(seed=0)
    a, _ = pol.predict(obs)
    assert a.shape == (3, 12) and a.dtype == np.float32
    one, _ = pol.predict(obs[0])
    np.testing.assert_array_equal(one, a[0])
    # at rest the action is (almost) the nominal one; a forward CoM velocity moves the ankles toes-down
    assert np.abs(a - venv.unwrapped.task.nominal_action).max() < 0.02
    moving = obs.copy()
    moving[:, venv.unwrapped.obs_layout["com_vel"].start] = 0.3  # forward CoM velocity
    b, _ = pol.predict(moving)
    assert np.all(b[:, pol.i_ankle_pitch] > a[:, pol.i_ankle_pitch])
    venv.close()
    for kw in ({"actuation": "torque"}, {"upper_body": "trunk_joints"}, {"upper_body": "none"}):
        env = gym.make(ENV_ID, **kw)
        p = make_policy("balance", env)
        o, _ = env.reset(seed=0)
        for _ in range(25):
            o, _, term, _, _ = env.step(p.predict(o)[0])
        assert not term, kw
        env.close()


@pytest.mark.parametrize("episodes", [10, pytest.param(20, marks=pytest.mark.slow)])
def test_balance_survives_default_pushes(episodes):
    out = evaluate(ENV_ID, lambda e: make_policy("balance", e), episodes=episodes, seed=0, num_envs=10,
                   env_kwargs={"pushes": True}, progress=False)
    m = out["result"]["metrics"]
    assert out["result"]["episodes"] == episodes
    assert m["fall_rate"] == 0.0 and m["episode_length_mean"] == 500


@pytest.mark.slow
@pytest.mark.parametrize("episodes", [20])
def test_nominal_hold_falls_more_than_balance(episodes):
    """Under the former default pushes (10-30 N s, any direction; beyond the ankle bound backwards)
    the capture-point feedback falls less often than holding the nominal pose (zero feedback)."""
    kw = {"pushes": True, "push_impulse": [10.0, 30.0]}
    rates = {}
    for name, gains in (("balance", {}), ("nominal", {"ankle_gain": 0.0})):
        out = evaluate(ENV_ID, lambda e, gains=gains: make_policy("balance", e, **gains), episodes=episodes, seed=0,
                       num_envs=min(episodes, 10), env_kwargs=kw, progress=False)
        rates[name] = out["result"]["metrics"]["fall_rate"]
    assert rates["nominal"] > rates["balance"], rates


# ----------------------------------------------------------------------------------------------- push sweep
@pytest.mark.parametrize("trials", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_push_sweep_coarse(trials):
    r = push_sweep(ENV_ID, lambda e: make_policy("balance", e), trials=trials, seed=0, directions=("+x", "-x"),
                   start=48.0, tol=4.0, progress=False)
    rows = {d["direction"]: d for d in r["directions"]}
    for d in ("+x", "-x"):
        row = rows[d]
        assert row["bracketed"]
        assert row["first_unrecoverable"] - row["max_recoverable_impulse"] <= 4.0 + 1e-9
        # within the coarse tolerance, the controller reaches at least ~the ankle-only bound
        assert row["max_recoverable_impulse"] + 4.0 >= 0.9 * row["ankle_only_bound"], row
    assert rows["+x"]["max_recoverable_impulse"] > rows["-x"]["max_recoverable_impulse"]
    with pytest.raises(ValueError, match="push_schedule"):
        push_sweep(ENV_ID, lambda e: make_policy("balance", e), env_kwargs={"push_schedule": []}, progress=False)
    with pytest.raises(ValueError, match="direction"):
        push_sweep(ENV_ID, lambda e: make_policy("balance", e), directions=("up",), progress=False)
    # every registered env takes deterministic pushes now (the pendulums since base="foot" on the DIP)
    assert sweepable_envs() == list(biped_envs.ENV_IDS)


def test_push_sweep_cli(tmp_path, capsys):
    from agents.cli import main
    path = tmp_path / "sweep.json"
    assert main(["push-sweep", "--trials", "1", "--start", "40", "--tol", "20", "--quiet",
                 "--policy-kwargs", "k_xi=1.0", "--json", str(path)]) == 0
    text = capsys.readouterr().out
    assert "ankle-only bound" in text and "+x" in text and "-y" in text
    data = json.loads(path.read_text())
    assert data["policy"] == "balance" and len(data["directions"]) == 4
    with pytest.raises(SystemExit, match="policy"):
        main(["push-sweep", "--policy", "nope", "--quiet"])
