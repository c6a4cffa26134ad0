"""Controllers judged by what they achieve on the envs (fixed seeds), and their models by MuJoCo."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import agents  # noqa: F401
from agents.controllers.dynamics import ankle_dynamics, dip_dynamics
from agents.evaluate import evaluate
from agents.policy import Policy, make_policy, policy_names

ANKLE = "biped_envs/AnklePrototype-v0"
DIP = "biped_envs/DoublePendulum-v0"


def _score(env_id, name, env_kwargs=None, episodes=1, **policy_kwargs):
    out = evaluate(env_id, lambda e: make_policy(name, e, **policy_kwargs), episodes=episodes, seed=0,
                   env_kwargs=env_kwargs or {}, progress=False)
    return out["result"]["metrics"]


def test_corrected_model_matching_beats_thesis_law_and_pid_on_thesis_steps():
    corrected = _score(ANKLE, "model-matching")
    thesis = _score(ANKLE, "model-matching", variant="thesis", a=0.8)
    pid = _score(ANKLE, "pid")
    assert corrected["tracking_rms_deg"] < 0.5
    assert corrected["tracking_rms_deg"] < 0.1 * thesis["tracking_rms_deg"]
    assert corrected["tracking_rms_deg"] < 0.1 * pid["tracking_rms_deg"]


def test_thesis_law_is_undamped():
    """SPEC §2: with v = r' + a (r - y) the loop y'' + a y = a r + r' never settles."""
    m = _score(ANKLE, "model-matching", variant="thesis", a=0.8)
    assert m["tracking_max_deg"] > 10.0


def test_lqr_keeps_double_pendulum_upright_from_5_degrees():
    m = _score(DIP, "lqr", {"task": "balance", "pushes": False}, episodes=4)
    assert m["fall_rate"] == 0.0
    assert m["episode_length_mean"] == 4000  # 8 s at 500 Hz, truncated not terminated


def test_zero_torque_double_pendulum_falls():
    m = _score(DIP, "zero", {"task": "balance", "pushes": False}, episodes=2)
    assert m["fall_rate"] == 1.0


@pytest.mark.parametrize("env_id", [ANKLE, DIP])
def test_every_policy_runs_in_batches_and_follows_protocol(env_id):
    venv = gym.make_vec(env_id, num_envs=3)
    obs, _ = venv.reset(seed=1)
    for name in policy_names(env_id):
        policy = make_policy(name, venv)
        assert isinstance(policy, Policy)
        action, state = policy.predict(obs, None, np.ones(3, bool))
        assert action.shape == (3, venv.single_action_space.shape[0])
        assert np.all(np.abs(action) <= 1.0) and action.dtype == np.float32
        single, _ = policy.predict(obs[0], None, np.ones(1, bool))
        assert single.shape == venv.single_action_space.shape
    venv.close()


def test_unknown_policy_and_policy_kwargs_are_rejected():
    env = gym.make(ANKLE)
    with pytest.raises(ValueError, match="policy='nope'.*lqr"):
        make_policy("nope", env)
    with pytest.raises(TypeError, match="unknown argument.*bogus.*allowed"):
        make_policy("model-matching", env, bogus=1)
    with pytest.raises(ValueError, match="variant='x'"):
        make_policy("model-matching", env, variant="x")
    with pytest.raises(ValueError, match="actuation='torque'"):
        make_policy("model-matching", gym.make(ANKLE, actuation="position"))


def _mujoco_dynamics(model, q, qd):
    d = mujoco.MjData(model)
    d.qpos[:], d.qvel[:] = q, qd
    mujoco.mj_forward(model, d)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, m)
    h = d.qfrc_bias + model.dof_damping * qd  # damping is passive: qfrc_passive = -damping qd
    return m, h


@pytest.mark.parametrize("env_id", [ANKLE, DIP])
def test_controller_model_matches_mujoco(env_id):
    """The controllers' closed-form models (agents.controllers.dynamics) against MuJoCo's M and bias."""
    env = gym.make(env_id)
    task = env.unwrapped.task
    p = task.params
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, qd = rng.uniform(-0.4, 0.4, 2), rng.uniform(-1, 1, 2)
        m_ref, h_ref = _mujoco_dynamics(task.model, q, qd)
        if env_id == ANKLE:
            m, h = ankle_dynamics(q[None], qd[None], p.mass, p.length, p.gravity, p.damping)
        else:
            m, h = dip_dynamics(q[None], qd[None], p.m1, p.l1, p.m2, p.l2, p.gravity, p.friction)
        np.testing.assert_allclose(m[0], m_ref, rtol=2e-3, atol=2e-3)
        np.testing.assert_allclose(h[0], h_ref, rtol=2e-3, atol=2e-2)


def test_zmp_aware_model_matching_keeps_free_foot_flat():
    """base="foot": the corrected law clips ankle torques to the sole's reaction range, so the ZMP
    stays inside the sole and the foot never tips; without the clip (huge margin off) it would."""
    m = _score(ANKLE, "model-matching", {"base": "foot", "reference": "min_jerk"}, episodes=4)
    assert m["fall_rate"] == 0.0
    assert m["zmp_margin_min_mm"] > 0.0
    assert m["tracking_rms_deg"] < 0.5
