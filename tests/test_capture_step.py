"""capture-step (agents/controllers/capture_step.py): capture-point stepping for TEO, and the step counter
(biped_envs/stepping.py).

Default tier: the policy builds and acts on single and batched observations, bad input is a one-line error, the
capture-point math and the planner's pure functions, the step counter; one large backward push (1.8 x m omega d)
that ``capture-step`` recovers with at least one step while ``balance`` falls on the same push and seed.
Slow tier: the push-sweep targets in all four directions (README / report: +x is outside TEO's capture region
under its commandable joint ranges and speed limits, so its 2.0 x target is an expected failure).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the envs)
from agents.controllers.balance import BalancePolicy
from agents.controllers.capture_region import (infinite_step_capture_distance, n_step_capture_distance,
                                               predicted_capture_point, predicted_com)
from agents.controllers.capture_step import CaptureStepPolicy
from agents.controllers.leg_statics import distribute_cop
from agents.controllers.step_planner import capture_step_target, side_step, swing_foot
from agents.experiments.push_sweep import ankle_only_bounds
from biped_envs.stepping import StepCounter, count_steps

ENV = "biped_envs/TEOBalance-v0"


# --------------------------------------------------------------------------- building and bad input
def test_builds_and_acts_on_single_and_batched_observations():
    env = gym.make(ENV)
    policy = CaptureStepPolicy(env)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1.0)
    venv = gym.make_vec(ENV, num_envs=3)
    batch = CaptureStepPolicy(venv)
    obs, _ = venv.reset(seed=[0, 1, 2])
    actions, _ = batch.predict(obs)
    assert actions.shape == (3,) + env.action_space.shape
    assert np.all(batch.mode == 0)                                 # standing still: the balance law, no step
    env.close()
    venv.close()


def test_env_without_a_second_foot_is_a_one_line_error():
    env = gym.make("biped_envs/AnklePrototype-v0")
    with pytest.raises(ValueError, match=r"capture-step.*two feet.*AnklePrototype-v0") as info:
        CaptureStepPolicy(env)
    assert "\n" not in str(info.value)
    env.close()


def test_unknown_and_bad_gains_are_rejected():
    env = gym.make(ENV)
    with pytest.raises(TypeError, match="step_tme"):
        CaptureStepPolicy(env, step_tme=0.3)
    with pytest.raises(Exception, match="step_time"):
        CaptureStepPolicy(env, step_time=0.0)
    env.close()


# --------------------------------------------------------------------------- math and planner
def test_capture_point_prediction_is_the_lipm_solution():
    omega, dt = 3.4, 0.3
    xi, cop = np.array([[0.2, 0.05]]), np.array([[0.1, 0.0]])
    np.testing.assert_allclose(predicted_capture_point(xi, cop, omega, dt), cop + (xi - cop) * math.exp(omega * dt))
    # the CoM's solution has xi's: c(t) + c_dot(t) / omega follows the capture point
    c, v = np.array([[0.0, 0.0]]), np.array([[0.5, 0.1]])
    h = 1e-6
    c_t = predicted_com(c, v, cop, omega, dt)
    v_t = (predicted_com(c, v, cop, omega, dt + h) - predicted_com(c, v, cop, omega, dt - h)) / (2 * h)
    np.testing.assert_allclose(c_t + v_t / omega, predicted_capture_point(c + v / omega, cop, omega, dt), atol=1e-8)


def test_n_step_capture_distances_grow_to_their_limit():
    r, step, t, w = 0.175, 0.4, 0.35, 3.39
    d = [n_step_capture_distance(n, r, step, t, w) for n in range(40)]
    assert d[0] == r and d[2] > d[1] > d[0] and all(b >= a for a, b in zip(d, d[1:]))
    assert d[1] == pytest.approx(step * math.exp(-w * t) + r)
    assert d[-1] == pytest.approx(infinite_step_capture_distance(r, step, t, w))


def test_planner_never_crosses_the_legs_and_steps_on_the_capture_points_side():
    xi_td = np.array([[0.3, -0.5], [0.3, 0.5]])
    target = capture_step_target(xi_td, np.zeros((2, 2)), np.array([1, 0]), 0.05, 0.18)
    assert target[0, 1] >= 0.18 and target[1, 1] <= -0.18          # left foot left of the stance, right right of it
    soles = np.array([[[0.0, -0.13], [0.0, 0.13]]] * 3)
    xi = np.array([[0.0, 0.3], [0.0, -0.3], [0.2, 0.01]])
    assert side_step(xi, soles, 0.13).tolist() == [True, True, False]
    # the side xi leaves to; on the mid-line the stance foot stays on xi's side
    assert swing_foot(xi, soles, 0.13).tolist() == [1, 0, 0]
    split = np.array([[[0.0, -0.13], [0.25, 0.13]]])               # left ahead: the right foot trails forward
    assert swing_foot(np.array([[0.4, 0.0]]), split, 0.13).tolist() == [0]


def test_cop_distribution_is_the_lever_rule():
    soles = np.array([[[0.0, -0.13], [0.0, 0.13]]])
    frac, local = distribute_cop(np.array([[0.0, 0.065]]), soles, 0.245, 0.14, 0.01)
    net = (frac[..., None] * (soles + local)).sum(axis=1)
    np.testing.assert_allclose(net, [[0.0, 0.065]], atol=1e-12)
    assert frac.sum() == pytest.approx(1.0) and frac[0, 1] > frac[0, 0]


# --------------------------------------------------------------------------- the step counter
def test_step_counter_counts_touch_downs_after_lift_off():
    up, down, half = 0.0, 1.0, 0.5
    # right foot: stance; left: lifts for 3 ticks, lands; chatter (1 tick below the lift threshold) is no step
    left = [half, half, up, up, up, down, down, 0.01, down, down, up, up, up]
    right = [half] * len(left)
    history = np.stack([right, left], axis=1)
    assert count_steps(history) == 1                               # the last lift-off has not landed yet
    history = np.concatenate([history, [[half, half]]])
    assert count_steps(history) == 2
    counter = StepCounter(2, 2)
    counter.update(np.array([[up, half], [half, half]]))
    counter.update(np.array([[up, half], [half, half]]))
    assert counter.update(np.array([[down, half], [half, half]])).tolist() == [1, 0]
    counter.reset([0])
    assert counter.steps.tolist() == [0, 0]
    with pytest.raises(ValueError, match="touch_fraction"):
        StepCounter(1, 2, lift_fraction=0.2, touch_fraction=0.1)
    with pytest.raises(ValueError, match="shape"):
        counter.update(np.zeros((3, 2)))


# --------------------------------------------------------------------------- one large push
def _pushed_episode(policy_class, impulse: np.ndarray, seed: int = 0, seconds: float = 4.0) -> tuple[bool, int]:
    """(fell, steps) of one episode with one pelvis push at 1 s (the push sweep's trial): the env's
    ``info["steps_taken"]``, checked against a StepCounter of the observation's foot forces."""
    venv = gym.make_vec(ENV, num_envs=1, push_schedule=[[1.0, float(impulse[0]), float(impulse[1])]],
                        episode_seconds=seconds)
    policy = policy_class(venv)
    counter = StepCounter(1, 2)
    forces = venv.unwrapped.task.obs_layout["foot_force"]
    obs, _ = venv.reset(seed=[seed])
    starts, state = np.ones(1, dtype=bool), None
    while True:
        action, state = policy.predict(obs, state, starts)
        obs, _, terminated, truncated, info = venv.step(action)
        starts = terminated | truncated
        counter.update(obs[:, forces])
        assert info["steps_taken"].tolist() == counter.steps.tolist()
        if terminated[0] or truncated[0]:
            venv.close()
            return bool(terminated[0]), int(info["steps_taken"][0])


def test_large_backward_push_is_recovered_by_stepping_where_balance_falls():
    env = gym.make(ENV)
    bound = ankle_only_bounds(env.unwrapped.task)["-x"]["j_max"]
    env.close()
    impulse = np.array([-1.8 * bound, 0.0])                    # 26.3 N s; balance recovers 17.8 (1.22 x)
    fell, steps = _pushed_episode(CaptureStepPolicy, impulse)
    assert not fell and steps >= 1
    fell_balance, steps_balance = _pushed_episode(BalancePolicy, impulse)
    assert fell_balance and steps_balance == 0


# --------------------------------------------------------------------------- slow: the push-sweep targets
TARGETS = {"+x": 2.0, "-x": 2.0, "+y": 1.3, "-y": 1.3}


@pytest.mark.slow
@pytest.mark.parametrize("direction", [
    pytest.param("+x", marks=pytest.mark.xfail(strict=True, reason=(
        "2.0 x m omega d forward lies outside TEO's N-step capture region under its commandable joint ranges and "
        "speed limits (agents.experiments.capture_regions: J_inf 44 N s = 1.39 x); capture-step recovers 1.42 x"))),
    "-x", "+y", "-y"])
def test_push_sweep_targets(direction):
    from agents.experiments.push_sweep import push_sweep

    result = push_sweep(ENV, CaptureStepPolicy, trials=3, directions=[direction], progress=False)
    row = result["directions"][0]
    assert row["ratio"] >= TARGETS[direction], row
