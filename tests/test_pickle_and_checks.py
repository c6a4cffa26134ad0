"""Gymnasium's generic env checks on every registered id, pickling, and BatchSim's stepping paths.

Ids come from ``biped_envs.ENV_IDS``, so a new id joins every check automatically.
"""

from __future__ import annotations

import copy
import pickle
import warnings
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import (
    check_action_space, check_observation_space, env_reset_passive_checker, env_step_passive_checker)

import biped_envs
from biped_envs.sim import (ROW_SPEC, THREAD_MIN_CALL_SECONDS, BatchSim, default_threads,
                            step_seconds_estimate)

IDS = sorted(biped_envs.ENV_IDS)
#: the walking envs' torso options (they change the spaces and the dynamics): (id, kwargs); the default tier's
#: single == vector check of each is tests/test_envs.py::test_variant_vector_equals_single_envs
TORSO_VARIANTS = [
    ("biped_envs/HOAP3Walk-v0", {"torso": "full", "upper_body_motion": "gait"}),
    ("biped_envs/HOAP3Walk-v0", {"torso": "rigid"}),
    ("biped_envs/HOAP3Walk-v0", {"torso": "emulator"}),
    ("biped_envs/HOAP3Walk-v0", {"torso": "emulator", "emulator_control": "policy"}),
    ("biped_envs/TEOWalk-v0", {"torso": "full", "upper_body_motion": "gait"}),
    ("biped_envs/TEOWalk-v0", {"torso": "rigid"}),
    ("biped_envs/TEOWalk-v0", {"torso": "emulator"}),
    ("biped_envs/TEOWalk-v0", {"torso": "emulator", "emulator_control": "policy"}),
]
TORSO_IDS = ["-".join([e.split("/")[1]] + [str(v) for v in kw.values()]) for e, kw in TORSO_VARIANTS]
TEO = "biped_envs/TEOBalance-v0"


def bits(x: Any) -> bytes:
    a = np.asarray(x)
    return repr(a.shape).encode() + a.astype(np.float64).tobytes()


def rollout(env: gym.Env, actions: np.ndarray) -> list[bytes]:
    """Bit patterns of (obs, reward, terminated, truncated) over ``actions``, resetting on episode end."""
    out = []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append(bits(obs) + bits(reward) + bits(terminated) + bits(truncated))
        if np.all(np.logical_or(terminated, truncated)):
            env.reset()
    return out


def actions_for(space: gym.Space, count: int, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(space.low, space.high, size=(count,) + space.shape).astype(space.dtype)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    env = gym.make(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)   # any checker complaint fails the test...
        warnings.filterwarnings("ignore", message=".*infinity.*")  # ...but unbounded observations are by design
        check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_passive_checker(env_id):
    env = gym.make(env_id, disable_env_checker=True).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_observation_space(env.observation_space)
        check_action_space(env.action_space)
        env_reset_passive_checker(env, seed=0)
        for a in actions_for(env.action_space, 5):
            env_step_passive_checker(env, a)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_trajectory(env_id):
    runs = []
    for _ in range(2):
        env = gym.make(env_id)
        obs, _ = env.reset(seed=11)
        runs.append([bits(obs)] + rollout(env, actions_for(env.action_space, 30)))
        env.close()
    assert runs[0] == runs[1]
    other = gym.make(env_id)
    assert bits(other.reset(seed=12)[0]) != runs[0][0] or env_id.endswith("Squat-v0"), \
        "a different seed should change the initial observation"
    other.close()


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_env_round_trip_continues_bit_identically(env_id, how):
    env = gym.make(env_id)
    env.reset(seed=5)
    acts = actions_for(env.action_space, 40)
    rollout(env, acts[:15])                              # mid-episode: warm start, pushes, rngs in flight
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    assert clone.unwrapped.core.sim is not env.unwrapped.core.sim
    assert rollout(clone, acts[15:]) == rollout(env, acts[15:])
    env.close()
    clone.close()


def test_renderer_is_not_pickled():
    """A live offscreen renderer (a GL context) is dropped on pickling and rebuilt by the clone's render()."""
    env = gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    frame = env.render()
    assert env.unwrapped._renderer is not None
    clone = pickle.loads(pickle.dumps(env))
    assert clone.unwrapped._renderer is None and clone.unwrapped._viewer is None
    assert np.array_equal(clone.render(), frame)
    env.close()
    clone.close()


@pytest.mark.parametrize("env_id", ["biped_envs/DoublePendulum-v0", TEO])
def test_vector_env_pickle_continues_bit_identically(env_id):
    venv = gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=2)
    acts = np.stack([actions_for(venv.action_space, 1, seed=s)[0] for s in range(30)])
    rollout(venv, acts[:10])
    clone = pickle.loads(pickle.dumps(venv))
    assert clone.unwrapped.core.sim.nthread == venv.unwrapped.core.sim.nthread
    assert rollout(clone, acts[10:]) == rollout(venv, acts[10:])
    venv.close()
    clone.close()


# ------------------------------------------------------------------ BatchSim paths
def _teo_sim_inputs(steps: int) -> tuple[mujoco.MjModel, int, np.ndarray, np.ndarray, np.ndarray]:
    env = gym.make(TEO)
    env.reset(seed=4)
    task, sim = env.unwrapped.task, env.unwrapped.core.sim
    rng = np.random.default_rng(0)
    ctrl = rng.uniform(-1, 1, size=(steps, task.model.nu)) * 0.2 * task.model.actuator_ctrlrange[:, 1]
    push = np.zeros((steps, task.model.nbody, 6))
    push[5:8, task.push_body, 0] = 150.0                # a push: contacts change, the warm start matters
    return task.model, task.frame_skip, sim.state[0].copy(), ctrl, push


def _run_sim(sim: BatchSim, state: np.ndarray, ctrl: np.ndarray, push: np.ndarray) -> np.ndarray:
    rows = np.arange(sim.nbatch)
    sim.set_rows(rows, np.tile(state, (sim.nbatch, 1)), np.zeros((sim.nbatch, sim.model.nsensordata)))
    out = []
    for u, f in zip(ctrl, push):
        sim.xfrc[:] = f
        sim.step(np.tile(u, (sim.nbatch, 1)))
        out.append(np.concatenate([sim.rows.ravel(), sim.sensordata.ravel()]))
    return np.array(out)


def test_single_row_fast_path_equals_batched_rows_and_plain_mj_step():
    """N = 1 (mj_step on one MjData) == every row of a threaded and an unthreaded batch ==
    a plain mj_step loop that keeps its own MjData (warm start carried)."""
    model, fs, state, ctrl, push = _teo_sim_inputs(20)
    single = _run_sim(BatchSim(model, 1, fs), state, ctrl, push)
    nrow = mujoco.mj_stateSize(model, ROW_SPEC)
    for threads in (0, 2):
        batched = _run_sim(BatchSim(model, 3, fs, nthread=threads), state, ctrl, push)
        per_row_state = batched[:, :3 * nrow].reshape(len(ctrl), 3, nrow)
        per_row_sensor = batched[:, 3 * nrow:].reshape(len(ctrl), 3, -1)
        for r in range(3):
            assert bits(per_row_state[:, r]) == bits(single[:, :nrow]), f"row {r}, {threads} threads"
            assert bits(per_row_sensor[:, r]) == bits(single[:, nrow:]), f"row {r}, {threads} threads"

    d = mujoco.MjData(model)
    mujoco.mj_setState(model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    plain = []
    for u, f in zip(ctrl, push):
        d.ctrl[:] = u
        d.xfrc_applied[:] = f
        for _ in range(fs):
            mujoco.mj_step(model, d)
        plain.append(np.concatenate([d.qpos, d.qvel, d.qacc_warmstart]))
    sim = BatchSim(model, 1, fs)
    got = _run_sim(sim, state, ctrl, push)
    mine = np.concatenate([got[:, sim.qpos_slice], got[:, sim.qvel_slice], got[:, sim._warm_slice]], axis=1)
    assert bits(mine) == bits(np.array(plain))
    assert np.abs(sim.warmstart()).max() > 0.0, "the warm start is carried, not reset to zero"


def test_default_threads_is_a_deterministic_cost_model():
    env = gym.make(TEO)
    model, fs = env.unwrapped.task.model, env.unwrapped.task.frame_skip
    assert default_threads(model, 1, fs, cpus=16) == 0
    assert default_threads(model, 64, fs, cpus=1) == 0
    for n in (2, 4, 16, 64, 1024):
        want = min(n, 8) if n * fs * step_seconds_estimate(model) >= THREAD_MIN_CALL_SECONDS else 0
        assert default_threads(model, n, fs, cpus=8) == want == default_threads(model, n, fs, cpus=8)
    assert default_threads(model, 1024, fs, cpus=8) == 8     # 1024 * 10 steps of 18 dofs: well above the bar
    assert default_threads(model, 2, fs, cpus=8) == 0        # 2 rows: below it


@pytest.mark.slow
@pytest.mark.parametrize("env_id, kwargs", TORSO_VARIANTS, ids=TORSO_IDS)
def test_torso_variants_check_env_and_round_trip(env_id, kwargs):
    """Gymnasium's checker, the same seed twice and a pickled clone, for each torso option."""
    env = gym.make(env_id, **kwargs).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error", category=UserWarning)
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env, skip_render_check=True)
    env.close()
    runs = []
    for _ in range(2):
        env = gym.make(env_id, **kwargs)
        obs, _ = env.reset(seed=11)
        runs.append([bits(obs)] + rollout(env, actions_for(env.action_space, 20)))
        env.close()
    assert runs[0] == runs[1]
    env = gym.make(env_id, **kwargs)
    env.reset(seed=5)
    acts = actions_for(env.action_space, 30)
    rollout(env, acts[:10])
    clone = pickle.loads(pickle.dumps(env))
    assert rollout(clone, acts[10:]) == rollout(env, acts[10:])
    env.close()
    clone.close()
