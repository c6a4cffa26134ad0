"""Pushes in the step info: ``info["push_active"]`` and ``info["push_force"]`` (:mod:`biped_envs.pushes`).

A scheduled push ``[t, J_x, J_y]`` of duration T acts from the first control step starting at or after t:
``push_active`` is True exactly in the steps that overlap [t0, t0 + T), ``push_force`` is J / T there (the
last step's scaled by its fraction inside the push when T is not a multiple of dt) and zeros elsewhere, so
sum(push_force * dt) is the impulse J. The sagittal double pendulum drops the lateral component. The same
force is ``core.state.push_force`` (the renderer's arrow), single env == vector-env row bit for bit.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped_envs  # noqa: F401  (registers the ids)

TEO = "biped_envs/TEOBalance-v0"
DIP = "biped_envs/DoublePendulum-v0"
ANKLE = "biped_envs/AnklePrototype-v0"


def run_pushed(env: gym.Env, seconds: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(step start times (K,), push_active (K,), push_force (K, 3)) of a single env held at its nominal action."""
    task = env.unwrapped.task
    env.reset(seed=0)
    action = task.nominal_action.astype(np.float32)
    starts, active, force = [], [], []
    for k in range(int(round(seconds / task.dt))):
        _, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
        assert isinstance(info["push_active"], bool)
        assert info["push_force"].shape == (3,) and info["push_force"].dtype == np.float64
        np.testing.assert_array_equal(env.unwrapped.core.state.push_force[0], info["push_force"])
        assert env.unwrapped.core.state.push_active[0] == info["push_active"]
        starts.append(k * task.dt)
        active.append(info["push_active"])
        force.append(info["push_force"])
    return np.array(starts), np.array(active), np.array(force)


def expected_window(starts: np.ndarray, t: float, duration: float) -> np.ndarray:
    """Steps overlapping [t0, t0 + duration), t0 the first step start at or after t."""
    t0 = starts[np.flatnonzero(starts >= t - 1e-9)[0]]
    return (starts >= t0 - 1e-9) & (starts < t0 + duration - 1e-9)


@pytest.mark.parametrize("env_id,impulse,delivered", [
    (TEO, (12.0, -5.0), (12.0, -5.0, 0.0)),
    (ANKLE, (4.0, 3.0), (4.0, 3.0, 0.0)),
    (DIP, (4.0, 3.0), (4.0, 0.0, 0.0)),      # sagittal model: along x only
])
def test_scheduled_push_shows_in_info_for_exactly_its_duration(env_id, impulse, delivered):
    t = 0.5
    env = gym.make(env_id, push_schedule=[t, *impulse])
    reset_info = env.reset(seed=0)[1]
    assert reset_info["push_active"] is False and not reset_info["push_force"].any()
    duration = env.unwrapped.task.settings.push.duration
    dt = env.unwrapped.task.dt
    starts, active, force = run_pushed(env, 1.0)
    window = expected_window(starts, t, duration)
    assert window.sum() == round(duration / dt)
    np.testing.assert_array_equal(active, window)
    assert not force[~window].any()
    np.testing.assert_allclose(force[window], np.tile(np.array(delivered) / duration, (window.sum(), 1)), rtol=1e-12)
    np.testing.assert_allclose(force.sum(axis=0) * dt, delivered, rtol=1e-12, atol=1e-12)
    env.close()


def test_partial_last_step_carries_the_rest_of_the_impulse(pendulum_config):
    """A duration of 2.5 control steps: three active steps, the last at half force; the impulse is exact."""
    cfg = pendulum_config("envs/teo_balance.yaml", {"push": {"duration": 0.05}})
    env = gym.make(TEO, push_schedule=[[0.2, 3.0, 4.0]], config=cfg)
    dt = env.unwrapped.task.dt
    assert dt == pytest.approx(0.02)
    starts, active, force = run_pushed(env, 0.5)
    on = np.flatnonzero(active)
    assert on.tolist() == [10, 11, 12]
    full = np.array([3.0, 4.0, 0.0]) / 0.05
    np.testing.assert_allclose(force[on], [full, full, 0.5 * full], rtol=1e-12)
    np.testing.assert_allclose(force.sum(axis=0) * dt, [3.0, 4.0, 0.0], rtol=1e-12)
    env.close()


def test_vector_rows_report_their_own_pushes_as_the_single_env():
    n, schedule = 3, [[0.1, 6.0, 0.0]]
    venv = gym.make_vec(TEO, num_envs=n, push_schedule=schedule)
    venv.unwrapped.core.set_push_schedule(1, [[0.2, 0.0, -8.0]])
    venv.unwrapped.core.set_push_schedule(2, [])
    single = gym.make(TEO, push_schedule=schedule)
    _, vinfo = venv.reset(seed=4)
    single.reset(seed=4)
    assert vinfo["push_active"].tolist() == [False] * n and vinfo["_push_active"].all()
    task = single.unwrapped.task
    actions = np.tile(task.nominal_action.astype(np.float32), (n, 1))
    seen = np.zeros(n, dtype=bool)
    for _ in range(20):
        _, _, _, _, vinfo = venv.step(actions)
        _, _, _, _, info = single.step(actions[0])
        assert vinfo["push_force"].shape == (n, 3) and vinfo["push_active"].shape == (n,)
        assert vinfo["_push_force"].all() and vinfo["_push_active"].all()
        assert info["push_force"].tobytes() == vinfo["push_force"][0].tobytes()
        assert info["push_active"] == vinfo["push_active"][0]
        np.testing.assert_array_equal(venv.unwrapped.core.state.push_force, vinfo["push_force"])
        seen |= vinfo["push_active"]
    assert seen.tolist() == [True, True, False]
    venv.close()
    single.close()


@pytest.mark.parametrize("env_id,config", [(ANKLE, "envs/ankle_prototype.yaml"), (DIP, "envs/double_pendulum.yaml")])
def test_random_pushes_show_their_force_for_their_whole_duration(env_id, config, pendulum_config):
    """Random balance pushes (on by default with ``task="balance"``; here frequent, before the unactuated
    pendulum falls): each push active for its whole duration at one constant horizontal force, its impulse in
    the configured range (along x only on the sagittal model)."""
    env = gym.make(env_id, task="balance", config=pendulum_config(config, {"push": {"interval": [0.05, 0.15]}}))
    task = env.unwrapped.task
    p = task.settings.push
    active, force = [], []
    env.reset(seed=1)
    for _ in range(int(round(10.0 / task.dt))):
        _, _, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        active.append(info["push_active"])
        force.append(info["push_force"])
        if terminated or truncated:
            break
    active, force = np.array(active), np.array(force)
    assert active.any()
    np.testing.assert_array_equal(active, np.abs(force).sum(axis=1) > 0)
    assert not force[:, 2].any()
    if task.platform.sagittal:
        assert not force[:, 1].any()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], active.astype(int), [0]])))
    for begin, end in zip(edges[::2], edges[1::2]):
        if end == len(active):
            continue   # cut off by the episode's end
        assert end - begin == math.ceil(p.duration / task.dt - 1e-9)
        assert (force[begin:end] == force[begin]).all()
        impulse = float(np.hypot(*force[begin:end, :2].sum(axis=0))) * task.dt
        assert impulse <= p.impulse[1] * (1 + 1e-9)
        if not task.platform.sagittal:
            assert impulse >= p.impulse[0] * (1 - 1e-9)
    env.close()


def test_check_env_is_clean_with_pushes():
    env = gym.make(DIP, push_schedule=[[0.0, 2.0, 0.0]]).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env, skip_render_check=True)
    env.close()
