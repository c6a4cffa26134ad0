"""DCM step adjustment (biped_envs/gait/step_adjustment.py) and its use in zmp-preview."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from agents.controllers.zmp_preview import without_push_recovery, zmp_preview_gains
from agents.registry import make_policy
from biped_envs.gait import GaitParameters, WalkingPatternGenerator, plan_footsteps
from biped_envs.gait.footsteps import LEFT, RIGHT
from biped_envs.gait.step_adjustment import StepAdjuster, StepAdjustment, StepLimits, clip_landing

HOAP3 = "biped_envs/HOAP3Walk-v0"
LIMITS = StepLimits(max_forward=0.12, max_backward=0.06, min_width=0.078, max_width=0.14)


def _plan():
    return plan_footsteps(4, 0.06, 0.088, single_support=0.5, double_support=0.2, initial_hold=0.8, final_hold=0.8)


def _params():
    return GaitParameters(T=0.01, z_c=0.27, preview_time=0.6)


def test_zero_error_gives_exactly_the_nominal_pattern():
    plan, params = _plan(), _params()
    adj = StepAdjuster(plan, params.gains(), 3, LIMITS)
    for k in range(adj.n_ticks):
        ks = np.full(3, k)
        adj.update(ks, np.zeros((3, 2)))
        com, vel, zmp_ref, feet = adj.tick(ks)
        assert not com.any() and not vel.any() and not zmp_ref.any() and not feet.any()


def test_committed_offsets_superpose_onto_the_nominal_pattern():
    """Nominal pattern + the adjuster's corrections == the pattern generator run on the shifted plan: the ZMP
    reference, the swing trajectory and the preview law are linear (the module docstring's claim)."""
    plan, params = _plan(), _params()
    shift = np.array([0.015, -0.01])
    offsets = np.zeros_like(plan.positions)
    offsets[3:] = shift                                     # footstep 3 (the second swing) and every later one
    shifted = dataclasses.replace(plan, positions=plan.positions + offsets)
    nominal = WalkingPatternGenerator(plan, params, 1).trajectory()
    moved = WalkingPatternGenerator(shifted, params, 1).trajectory()
    adj = StepAdjuster(plan, params.gains(), 1, LIMITS)
    adj.offsets[0] = offsets
    adj.committed[0] = offsets
    adj._active[0] = True
    com = np.empty((adj.n_ticks, 2))
    feet = np.empty((adj.n_ticks, 2, 2))
    zmp = np.empty((adj.n_ticks, 2))
    for k in range(adj.n_ticks):
        c, _, z, f = adj.tick(np.array([k]))
        com[k], zmp[k], feet[k] = c[0], z[0], f[0]
    np.testing.assert_allclose(nominal["com"][:, :2] + com, moved["com"][:, :2], atol=1e-9)
    np.testing.assert_allclose(nominal["zmp_ref"] + zmp, moved["zmp_ref"], atol=1e-12)
    np.testing.assert_allclose(nominal["feet_pos"][..., :2] + feet, moved["feet_pos"][..., :2], atol=1e-12)
    assert np.abs(com).max() > 0.5 * np.abs(shift).max()     # the CoM did follow the shifted footsteps


def test_clip_landing_keeps_reach_and_never_crosses():
    stance = np.zeros((4, 2))
    yaw = np.array([0.0, 0.0, 0.0, math.pi / 2])
    side = np.array([LEFT, LEFT, RIGHT, LEFT], dtype=float)
    landing = np.array([[0.5, 0.1], [0.0, -0.05], [-0.2, -0.3], [0.0, 0.3]])
    out = clip_landing(landing, stance, yaw, side, LIMITS)
    np.testing.assert_allclose(out[0], [0.12, 0.1])           # reach forward
    np.testing.assert_allclose(out[1], [0.0, 0.078])          # a left foot stays left of the stance foot
    np.testing.assert_allclose(out[2], [-0.06, -0.14])        # back and out, on the right
    np.testing.assert_allclose(out[3], [-0.078, 0.12], atol=1e-12)   # the stance frame turns with the yaw


def test_update_places_the_swing_foot_along_the_dcm_error_and_commits_at_the_freeze():
    plan, params = _plan(), _params()
    law = StepAdjustment(gain=1.0, max_growth=2.0, deadband=0.004, freeze=0.25)
    adj = StepAdjuster(plan, params.gains(), 1, LIMITS, law)
    swing = np.flatnonzero(adj._swing == 2)                   # the first swing's ticks
    k = np.array([swing[5]])
    adj.update(k, np.array([[0.01, 0.0]]))                   # 1 cm of DCM error, forward
    growth = min(math.exp(adj.omega * adj._t_rem[k[0]]), 2.0)
    assert adj.offsets[0, 2, 0] == pytest.approx(growth * 0.006)
    assert np.all(adj.offsets[0, 3:] == adj.offsets[0, 2])   # the later footsteps move with it
    assert not adj.committed.any()                           # the pattern's CoM does not follow yet
    late = np.array([swing[-2]])                             # inside the freeze: the landing stays, and commits
    adj.update(late, np.array([[0.05, 0.0]]))
    assert adj.offsets[0, 2, 0] == pytest.approx(growth * 0.006)
    np.testing.assert_array_equal(adj.committed[0, 2:], adj.offsets[0, 2:])
    adj.update(np.array([0]), np.array([[0.05, 0.0]]))       # the initial hold: nothing swings
    assert adj.offsets[0, 2, 0] == pytest.approx(growth * 0.006)
    adj.reset()
    assert not adj.offsets.any() and not adj.committed.any()


@pytest.mark.parametrize("kwargs, name", [
    ({"min_width": -0.01}, "step_min_width"),
    ({"max_width": 0.05}, "step_max_width"),
    ({"max_forward": 0.0}, "step_max_forward"),
])
def test_bad_limits_name_the_parameter(kwargs, name):
    base = dict(max_forward=0.12, max_backward=0.06, min_width=0.078, max_width=0.14)
    with pytest.raises(ValueError, match=name):
        StepLimits(**{**base, **kwargs})


@pytest.mark.parametrize("kwargs, name", [({"gain": 1.5}, "step_gain"), ({"max_growth": 0.5}, "step_max_growth"),
                                          ({"deadband": -1.0}, "step_deadband"), ({"freeze": 1.0}, "step_freeze")])
def test_bad_law_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        StepAdjustment(**kwargs)


def test_policy_rejects_bad_step_kwargs():
    env = gym.make("biped_envs/HOAP3Walk-v0", steps=2)
    with pytest.raises(ValueError, match="step_min_width"):
        make_policy("zmp-preview", env, step_min_width=-0.1)
    with pytest.raises(TypeError, match="step_gainz"):
        make_policy("zmp-preview", env, step_gainz=0.5)


def test_resolved_kwargs_hold_every_setting():
    resolved = zmp_preview_gains("biped_envs/HOAP3Walk-v0", {"dcm_gain": 1.0})
    assert resolved["dcm_gain"] == 1.0 and resolved["step_adjustment"] is True and "step_max_width" in resolved
    assert without_push_recovery("biped_envs/TEOWalk-v0") == {"step_adjustment": False}


def _actions(env_id: str, kwargs: dict, seeds: list[int], ticks: int, **env_kwargs) -> np.ndarray:
    """zmp-preview's actions (steps, rows, nu) on a vector env with one seed per row (autoreset rows restart)."""
    n = len(seeds)
    env = gym.make_vec(env_id, num_envs=n, **env_kwargs)
    policy = make_policy("zmp-preview", env, **kwargs)
    obs, _ = env.reset(seed=seeds)
    starts = np.ones(n, dtype=bool)
    out = []
    for _ in range(ticks):
        action, _ = policy.predict(obs, None, starts)
        out.append(np.asarray(action).copy())
        obs, _, term, trunc, _ = env.step(action)
        starts = term | trunc
    env.close()
    return np.array(out)


#: a 2-step walk (swings at 1.4-2.2 s and 2.6-3.4 s) pushed back in its first swing and sideways in its second
PUSHED = {"steps": 2, "push_schedule": [[1.6, -1.8, 0.0], [2.8, 0.0, 1.6]]}


def test_no_offsets_means_the_walk_without_step_adjustment_bit_for_bit():
    """An adjustment that never acts (a deadband no error reaches) leaves every action as with it off."""
    off = _actions(HOAP3, {"step_adjustment": False}, [3, 4], 450, **PUSHED)
    idle = _actions(HOAP3, {"step_adjustment": True, "step_deadband": 10.0}, [3, 4], 450, **PUSHED)
    np.testing.assert_array_equal(off, idle)


def test_step_adjustment_rows_are_independent():
    """Single env == a row of a vector env, bit for bit, with pushes that make the adjustment act."""
    many = _actions(HOAP3, {}, [4, 5, 6], 450, **PUSHED)
    moved = []
    for row, seed in enumerate((4, 5, 6)):
        env = gym.make(HOAP3, **PUSHED)
        policy = make_policy("zmp-preview", env)
        assert policy.gains["step_adjustment"]
        obs, _ = env.reset(seed=seed)
        start = True
        for t in range(450):
            action, _ = policy.predict(obs, None, np.array([start]))
            start = False
            np.testing.assert_array_equal(action, many[t, row])
            obs, _, term, trunc, _ = env.step(action)
            if term or trunc:
                break
        moved.append(np.abs(policy.adjuster.offsets).max())
        env.close()
    assert max(moved) > 0.005, moved                               # the pushes did move a footstep
