"""Task-space corrections of the capture-point ``balance`` controller (``BalancePolicy.act_corrected``), the inputs
of the ``residual_space: task`` residual behind ``ppo-teo-balance``: a zero correction is the controller bit for
bit, each correction moves only its joints by the law's own conversion, and a wrong shape is a clear error."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the envs)
from agents.registry import make_policy

TEO = "biped_envs/TEOBalance-v0"


def _pushed_observations(policy, obs: np.ndarray) -> np.ndarray:
    """Reset observations with the CoM velocity of a 0 / 10 / 30 / 60 N s pelvis push along +x, -x, +y, -y
    (cdot = J / m), so that the capture point lies inside, at and beyond the shrunk support rectangle."""
    sl = policy.task.obs_layout["com_vel"]
    out = np.repeat(obs[:1].astype(np.float64), 4 * 4, axis=0)
    dirs = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    impulses = np.array([0.0, 10.0, 30.0, 60.0])
    out[:, sl.start:sl.start + 2] += (impulses[:, None, None] * dirs[None]).reshape(-1, 2) / policy.mass
    return out


def test_zero_balance_correction_is_the_controller_each_moves_its_joints_and_a_wrong_shape_fails():
    env = gym.make_vec(TEO, num_envs=2)
    obs0, _ = env.reset(seed=3)
    for kwargs in ({}, {"hip_gain": 2.0, "trunk_kp": 0.5, "trunk_kd": 0.05}):
        _check_corrections(make_policy("balance", env, **kwargs), obs0)
    policy = make_policy("balance", env)
    with pytest.raises(ValueError, match=r"correction has shape \(2, 2\); expected \(2, 10\) = cop_shift_x"):
        policy.act_corrected(obs0.astype(np.float64), None, np.ones(2, bool), np.zeros((2, 2)))
    env.close()


def _check_corrections(policy, obs0: np.ndarray) -> None:
    obs = _pushed_observations(policy, obs0)
    n, starts = obs.shape[0], np.ones(obs.shape[0], bool)
    base, _ = policy.act(obs, None, starts)
    k = len(policy.CORRECTIONS)
    assert k == len(policy.correction_scale) == 10
    zero, _ = policy.act_corrected(obs, None, starts, np.zeros((n, k)))
    assert np.array_equal(zero, base) and np.array_equal(policy.act_corrected(obs, None, starts, None)[0], base)
    # the clip of the law is active in some rows (the 60 N s pushes), so the zero path went through it
    xi, _, _ = policy.capture_point(obs)
    assert np.any(np.abs(xi - policy.xi_ref) > policy.clip_hi - policy.xi_ref)

    q_base = policy.targets(obs)
    names = np.array(policy.act_joints)
    # a CoP shift of 1 cm forward, on the 0 N s rows (p_d inside the rectangle): both ankle pitches by
    # pitch_per_m * 1 cm (the quasi-static ankle conversion m g dp / (n kp)), nothing else
    rest = np.arange(4)
    shift = np.zeros((n, k))
    shift[:, 0] = 0.01
    dq = policy.targets(obs, shift)[rest] - q_base[rest]
    moved = np.flatnonzero(np.any(dq != 0.0, axis=0))
    assert sorted(names[moved]) == ["left_ankle_pitch", "right_ankle_pitch"]
    np.testing.assert_allclose(dq[:, policy.i_ankle_pitch], 0.01 * policy.pitch_per_m[None].repeat(len(rest), 0),
                               rtol=1e-9)
    # a huge CoP shift stops at the support rectangle's edge (the sole), not beyond
    big = np.zeros((n, k))
    big[:, 1] = 1.0
    _, c, _ = policy.capture_point(obs)
    roll = policy.targets(obs, big)[:, policy.i_ankle_roll] - policy.base_targets(obs)[:, policy.i_ankle_roll]
    np.testing.assert_allclose(roll, -(policy.rect_hi[1] - c[:, 1:2]) * policy.roll_per_m[None], rtol=1e-9)
    # a trunk lean goes into both hips' pitch (resp. roll) targets, exactly
    for col, idx in ((2, policy.i_hip_pitch), (3, policy.i_hip_roll)):
        lean = np.zeros((n, k))
        lean[:, col] = 0.1
        dq = policy.targets(obs, lean) - q_base
        assert sorted(np.flatnonzero(np.any(dq != 0.0, axis=0))) == sorted(idx)
        np.testing.assert_allclose(dq[:, idx], 0.1, rtol=1e-12)
    # a foot placement moves only that leg, by joint changes whose forward kinematics (the MuJoCo model, a second
    # method next to the analytic IK) moves that sole by the offset relative to the pelvis; the floor stops a
    # downward offset, and a lift of 3 cm bends hip, knee and ankle pitch of that leg only
    import mujoco

    model = policy.task.model
    data = mujoco.MjData(model)
    site = policy.task.spec.feet[0].sole_site   # the right sole

    def sole(q_legs: np.ndarray) -> np.ndarray:
        data.qpos[:] = policy.task.standing_qpos
        for col, name in enumerate(policy.act_joints):
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = q_legs[col]
        mujoco.mj_kinematics(model, data)
        return data.site(site).xpos - data.qpos[:3]

    q_nom = np.array([policy.task.standing_qpos[model.jnt_qposadr[model.joint(j).id]] for j in policy.act_joints])
    for offset in ([0.06, 0.0, 0.0], [0.0, -0.04, 0.03], [-0.05, 0.02, 0.05]):
        place = np.zeros((1, k))
        place[0, 4:7] = offset
        dq = policy.targets(obs[:1], place) - policy.targets(obs[:1])
        assert all(name.startswith("right_") for name in names[np.flatnonzero(dq[0] != 0.0)])
        np.testing.assert_allclose(sole(q_nom + dq[0]) - sole(q_nom), offset, atol=2e-3)
    down = np.zeros((1, k))
    down[0, 9] = -0.05
    assert np.array_equal(policy.targets(obs[:1], down), policy.targets(obs[:1]))

