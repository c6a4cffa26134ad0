"""Walking on velocity commands: the online pattern generator, the command process and the joystick envs."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from agents.evaluate import evaluate, velocity_tracking_errors
from agents.registry import make_policy
from biped_envs.commands import CommandRows, CommandSettings
from biped_envs.gait.online import CommandGait, CommandPatternGenerator
from biped_envs.gait.pattern_generator import GaitParameters
from biped_envs.gait.phases import FINAL_STANCE

HOAP3 = "biped_envs/HOAP3Joystick-v0"
TEO = "biped_envs/TEOJoystick-v0"
GAIT = CommandGait(GaitParameters(T=0.01, z_c=0.27, preview_time=0.75, step_height=0.015), 0.8, 0.4, 0.088)
FEET = np.array([[0.0, -0.044], [0.0, 0.044]])


def _run(gen: CommandPatternGenerator, commands) -> list[dict]:
    out = []
    for k in range(len(commands)):
        out.append(gen.sample())
        gen.advance(commands[k])
    return out


def test_generator_walks_the_command_and_stops_in_double_support():
    gen = CommandPatternGenerator(GAIT, FEET, 0.0, 1)
    v = 0.06
    cmd = np.zeros((2000, 1, 3))
    cmd[100:1300, 0, 0] = v                                   # walk 12 s from t = 1 s, then stop
    log = _run(gen, cmd)
    zmp_err = max(float(np.abs(s["zmp"] - s["zmp_ref"]).max()) for s in log)
    assert zmp_err < 0.003                                    # the cart-table ZMP follows the reference
    jumps = max(float(np.abs(b["com"] - a["com"]).max()) for a, b in zip(log, log[1:]))
    assert jumps < 0.002                                      # re-plans do not jerk the CoM (< 0.2 m/s x 10 ms)
    end = log[-1]
    assert end["phase"][0] == FINAL_STANCE
    feet = end["feet_pos"][0, :, :2]
    np.testing.assert_allclose(feet[1] - feet[0], [0.0, 0.088], atol=1e-12)   # side by side, the stance width
    ts = GAIT.step_period
    steps = int(end["steps_completed"][0])
    # every advancing step moves the path v T_s; the walk started after a one-preview-time hold
    assert feet[0, 0] == pytest.approx(v * ts * (steps - 1), abs=1e-9)
    assert steps == pytest.approx((12.0 - gen.start_hold) / ts + 1, abs=1.0)
    np.testing.assert_allclose(end["com"][0, :2], feet.mean(axis=0), atol=1e-3)   # CoM over the stance centre


def test_generator_turns_and_keeps_the_step_in_progress_on_a_command_change():
    gen = CommandPatternGenerator(GAIT, FEET, 0.0, 2)
    cmd = np.zeros((1500, 2, 3))
    cmd[:, :, 0] = 0.05
    cmd[700:, 1] = [0.05, 0.0, 0.08]                          # row 1 starts turning mid-walk
    log = _run(gen, cmd)
    for k in range(700):                                      # identical until the change
        np.testing.assert_array_equal(log[k]["feet_pos"][0], log[k]["feet_pos"][1])
    plan_at_change = None
    # the footstep in progress at the change lands where it was planned
    for k in range(699, 1500):
        if log[k]["steps_completed"][1] > log[699]["steps_completed"][1]:
            plan_at_change = k
            break
    assert plan_at_change is not None
    np.testing.assert_array_equal(log[plan_at_change]["feet_pos"][0], log[plan_at_change]["feet_pos"][1])
    assert log[-1]["feet_yaw"][1].max() > 0.2 and log[-1]["feet_yaw"][0].max() == 0.0


def test_generator_rows_are_independent():
    cmd = np.zeros((900, 3, 3))
    cmd[50:, 0, 0] = 0.05
    cmd[200:, 1] = [0.03, 0.005, -0.05]
    many = _run(CommandPatternGenerator(GAIT, FEET, 0.0, 3), cmd)
    one = _run(CommandPatternGenerator(GAIT, FEET, 0.0, 1), cmd[:, 1:2])
    for a, b in zip(many, one):
        for key in ("com", "zmp_ref", "feet_pos", "phase"):
            np.testing.assert_array_equal(a[key][1], b[key][0])


def test_command_process_draws_holds_and_schedules():
    s = CommandSettings(vx=(0.0, 0.06), vy=(-0.01, 0.01), yaw_rate=(-0.1, 0.1), interval=(2.0, 6.0),
                        stand_probability=0.0)
    rows = CommandRows(s, 2)
    rngs = [np.random.default_rng(1), np.random.default_rng(1)]
    for r in range(2):
        rows.reset_row(r, rngs[r])
    np.testing.assert_array_equal(rows.value[0], rows.value[1])
    assert np.all(rows.value[0] >= s.low) and np.all(rows.value[0] <= s.high)
    first, due = rows.value[0].copy(), rows.next_change[0]
    assert 2.0 <= due <= 6.0
    rows.update(np.array([0]), np.array([due - 0.01]), rngs[:1])
    np.testing.assert_array_equal(rows.value[0], first)
    rows.update(np.array([0]), np.array([due]), rngs[:1])
    assert np.any(rows.value[0] != first)
    sched = CommandRows(s, 1, schedule=np.array([[0.0, 0.05, 0.0, 0.0], [3.0, 0.0, 0.0, 0.0]]))
    sched.reset_row(0, np.random.default_rng(0))
    np.testing.assert_array_equal(sched.value[0], [0.05, 0.0, 0.0])
    sched.update(np.array([0]), np.array([3.0]), [np.random.default_rng(0)])
    np.testing.assert_array_equal(sched.value[0], [0.0, 0.0, 0.0])


@pytest.mark.parametrize("kwargs, match", [
    ({"command": [0.5, 0.0, 0.0]}, "outside command_range"),
    ({"command": [0.05, 0.0]}, "command"),
    ({"command_interval": [-1.0, 2.0]}, "command_interval"),
    ({"command_interval": [3.0, 2.0]}, "command_interval"),
    ({"command_schedule": [[1.0, 0.05, 0.0, 0.0]]}, "t=0"),
    ({"command_schedule": [[0.0, 0.05, 0.0]]}, "command_schedule row 0"),
    ({"command_schedule": [[0.0, 0.05, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]}, "increase"),
    ({"command": [0.05, 0.0, 0.0], "command_schedule": [[0.0, 0.0, 0.0, 0.0]]}, "not both"),
    ({"command_range": [[0.0, 0.3], [0.0, 0.0], [0.0, 0.0]]}, "command_range"),
    ({"command_range": [[0.0, 0.05], [0.0, 0.0]]}, "command_range"),
    ({"stand_probability": 1.5}, "stand_probability"),
])
def test_bad_commands_are_refused_at_construction(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(HOAP3, **kwargs)


def test_fixed_plan_kwargs_are_not_joystick_kwargs():
    with pytest.raises(TypeError, match="steps"):
        gym.make(HOAP3, steps=4)


def test_a_zero_command_stands_and_the_observation_holds_the_command():
    env = gym.make(TEO, command=[0.0, 0.0, 0.0], episode_seconds=2.0)
    lay = env.unwrapped.task.obs_layout
    obs, _ = env.reset(seed=0)
    pol = make_policy("zmp-preview", env)
    start = True
    while True:
        a, _ = pol.predict(obs, None, np.array([start]))
        start = False
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert not term and info["phase"] == FINAL_STANCE and info["steps_completed"] == 0
    np.testing.assert_array_equal(obs[lay["command"]], [0.0, 0.0, 0.0])
    assert info["distance_m"] < 0.01


def test_zmp_preview_single_equals_vector_on_a_joystick_env():
    kw = {"command_schedule": [[0.0, 0.05, 0.0, 0.0], [2.0, 0.06, 0.008, 0.05]], "episode_seconds": 4.0}
    venv = gym.make_vec(HOAP3, num_envs=2, **kw)
    pol = make_policy("zmp-preview", venv)
    obs, _ = venv.reset(seed=[3, 4])
    acts = []
    for i in range(400):
        a, _ = pol.predict(obs, None, np.array([i == 0] * 2))
        obs, *_ = venv.step(a)
        acts.append(a)
    venv.close()
    env = gym.make(HOAP3, **kw)
    p1 = make_policy("zmp-preview", env)
    o, _ = env.reset(seed=4)
    for i in range(400):
        a, _ = p1.predict(o, None, np.array([i == 0]))
        np.testing.assert_array_equal(a, acts[i][1])
        o, *_ = env.step(a)


def test_step_adjustment_is_refused_on_the_online_pattern():
    with pytest.raises(ValueError, match="step_adjustment"):
        make_policy("zmp-preview", gym.make(HOAP3), step_adjustment=True)


def test_velocity_tracking_errors_leave_out_the_first_stride():
    n, stride = 100, 10
    cmd = np.zeros((n, 3))
    cmd[:50, 0] = 0.1
    cmd[50:, 2] = 0.2
    vel = np.zeros((n, 2))
    vel[:50, 0] = 0.1
    vel[10:20, 0] = 0.3                           # the second window of the first hold is off by 0.2
    yaw = np.zeros(n)
    yaw[50:] = 0.2
    yaw[:10] = 5.0                                # inside the left-out first stride
    lin, ang = velocity_tracking_errors(cmd, vel, yaw, stride)
    assert lin.size == 8                          # 4 windows per hold of 50 samples after its first stride
    np.testing.assert_allclose(lin[0], 0.2)
    np.testing.assert_allclose(lin[1:4], 0.0, atol=1e-15)
    np.testing.assert_allclose(lin[4:], 0.0, atol=1e-15)   # the turning hold commands no linear velocity, gets none
    np.testing.assert_allclose(ang, 0.0, atol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("env_id, top_speed", [(HOAP3, 0.067), (TEO, 0.125)])
def test_zmp_preview_walks_the_default_commands(env_id, top_speed):
    """The issue's protocol: 20 episodes of 20 s, commands resampled over the default range: no fall, the stride-
    averaged velocity error within 20 % of the range's largest speed."""
    out = evaluate(env_id, lambda env: make_policy("zmp-preview", env), 20, seed=0, num_envs=20, progress=False,
                   trace_episodes=0)
    m = out["result"]["metrics"]
    assert m["fall_rate"] == 0.0
    assert m["velocity_windows"] >= 20
    assert m["velocity_error_rms_mps"] <= 0.2 * top_speed
    assert m["yaw_rate_error_rms_radps"] <= 0.2 * 0.08 or env_id == TEO
    assert not math.isnan(m["yaw_rate_error_rms_radps"])
