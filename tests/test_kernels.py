"""The compiled per-step kernels against the NumPy implementations they twin: the tasks' steps
(:mod:`biped_envs.tasks.pendulum_kernel`, :mod:`biped_envs.tasks.teo_balance_kernel`, the knee-bend reference of
:mod:`biped_envs.tasks.teo_squat`), the core's guards (:data:`biped_envs.core.GUARDS`) and the leg IK
(:func:`biped_envs.kernels.leg_ik`).

Two envs with the same seed and actions, one stepping through the kernel, one through the tasks' NumPy
code (the fallback without numba): observations, ZMPs, support counts and terminations must agree bit for
bit; the reward terms behind ``exp``/``expm1``/``acos`` and the margins and polygons behind ``atan2``
headings to a few ulp, the documented difference of LLVM's and NumPy's transcendental functions.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs import core as core_module
from biped_envs import kernels
from biped_envs.core import COMPILED_GUARDS, MAX_JOINT_SPEED, NUMPY_GUARDS, BatchCore
from biped_envs.tasks import pendulum, pendulum_kernel, teo_balance, teo_balance_kernel

pytestmark = pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed (the 'fast' extra)")

#: largest accepted difference, in units of the double epsilon at max(1, |value|), of kernel terms
#: behind a transcendental function (each within 1 ulp; a mean of two kernels and a weighted sum of five)
ULP_TOLERANCE = 4

CASES = [("biped_envs/AnklePrototype-v0", {}), ("biped_envs/AnklePrototype-v0", {"base": "foot"}),
         ("biped_envs/DoublePendulum-v0", {}), ("biped_envs/DoublePendulum-v0", {"task": "balance"}),
         ("biped_envs/AnklePrototype-v0", {"reference": "min_jerk"}),
         ("biped_envs/TEOBalance-v0", {"pushes": True}), ("biped_envs/TEOSquat-v0", {})]

#: info entries computed through a transcendental function (besides the reward terms): the free foot's
#: margin (``atan2`` of its heading), TEO's polygon and margins (``atan2`` of the sole headings) and tilt (``acos``)
NEAR = {"zmp_margin", "capture_point_margin", "support_polygon", "pelvis_tilt"}


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return bool(np.all(np.abs(a - b) <= ULP_TOLERANCE * np.finfo(float).eps * np.maximum(1.0, np.abs(b))))


@pytest.mark.parametrize("env_id,kwargs", CASES)
def test_task_kernel_equals_numpy_implementation(env_id, kwargs):
    n, steps = 3, 250 if "TEO" not in env_id else 120
    fast = gym.make_vec(env_id, num_envs=n, **kwargs)
    plain = gym.make_vec(env_id, num_envs=n, **kwargs)
    assert fast.unwrapped.task.use_kernel
    plain.unwrapped.task.use_kernel = False
    o1, _ = fast.reset(seed=11)
    o2, _ = plain.reset(seed=11)
    assert o1.tobytes() == o2.tobytes()
    rng = np.random.default_rng(5)
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, (n,) + fast.single_action_space.shape).astype(np.float32)
        o1, r1, te1, tu1, i1 = fast.step(a)
        o2, r2, te2, tu2, i2 = plain.step(a)
        assert o1.tobytes() == o2.tobytes()
        assert te1.tobytes() == te2.tobytes() and tu1.tobytes() == tu2.tobytes()
        assert list(i1) == list(i2)
        for key in i1:
            x, y = np.asarray(i1[key]), np.asarray(i2[key])
            assert x.dtype == y.dtype and x.shape == y.shape, key
            if key.startswith("reward/") or key in NEAR:
                assert _close(x, y), (key, x, y)
            else:
                assert x.tobytes() == y.tobytes(), (key, x, y)
        assert _close(r1, r2), (r1, r2)
    fast.close()
    plain.close()


def test_diverged_kernel_equals_numpy_test(monkeypatch):
    """The compiled divergence test flags exactly the rows the NumPy one flags: NaN / inf in the state or
    the sensors, a clock jump, a joint speed at or beyond the limit or NaN, an overflowing sum."""
    env = gym.make_vec("biped_envs/DoublePendulum-v0", num_envs=8)
    env.reset(seed=0)
    core: BatchCore = env.unwrapped.core
    sim = core.sim
    env.step(np.zeros((8,) + env.single_action_space.shape, dtype=np.float32))
    t = core.time()
    qv = sim.qvel_slice
    sim.state[1, qv.start] = np.nan
    sim.sensordata[2, 0] = np.inf
    sim.state[3, 0] += 1.0                       # clock jump
    sim.state[4, qv.start] = MAX_JOINT_SPEED     # at the limit: diverged
    sim.state[5, qv.start + 1] = -2 * MAX_JOINT_SPEED
    sim.sensordata[6, :2] = (1e308, 1e308)       # finite entries whose sum overflows: not diverged
    compiled = core._diverged(t)
    monkeypatch.setattr(core_module, "GUARDS", NUMPY_GUARDS)
    plain = core._diverged(t)
    assert plain.tolist() == [False, True, True, True, True, True, False, False]
    assert compiled.tolist() == plain.tolist()
    env.close()


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_clip_action_kernel_equals_numpy_clip(dtype, monkeypatch):
    """check_action through the kernel: the same float64 values as NumPy's clip, a fresh array, and the
    same error for a non-finite entry."""
    env = gym.make_vec("biped_envs/DoublePendulum-v0", num_envs=4)
    core: BatchCore = env.unwrapped.core
    action = np.random.default_rng(2).normal(scale=1.5, size=(4, core.nu)).astype(dtype)
    action[0, 0], action[1, 0] = 1.0, -1.0
    assert core_module.GUARDS is COMPILED_GUARDS
    compiled = core.check_action(action)
    assert compiled.dtype == np.float64 and not np.shares_memory(compiled, action)
    monkeypatch.setattr(core_module, "GUARDS", NUMPY_GUARDS)
    plain = core.check_action(action)
    assert compiled.tobytes() == plain.tobytes()
    assert compiled.min() == -1.0 and compiled.max() == 1.0
    action[2, 1] = np.nan
    for guards in (COMPILED_GUARDS, NUMPY_GUARDS):
        monkeypatch.setattr(core_module, "GUARDS", guards)
        with pytest.raises(ValueError, match=r"NaN or inf \(env 2, component 1"):
            core.check_action(action)
    env.close()


def test_kernel_terms_are_the_tasks_reward_terms():
    """The kernels' named reward terms are the tasks' (TEO: all of them, in summation order; the pendulum: the
    terms it computes, in the tasks' order), and their named records carry every term's weight and output."""
    assert teo_balance_kernel.TERMS == teo_balance.REWARD_TERMS
    assert [t for t in pendulum.REWARD_ORDER if t in pendulum_kernel.TERMS] == list(pendulum_kernel.TERMS)
    for module, out in ((teo_balance_kernel, teo_balance_kernel.OUTPUTS),
                        (pendulum_kernel, pendulum_kernel.outputs_dtype(2))):
        assert {f"w_{t}" for t in module.TERMS} <= set(module.CONSTANTS.names)
        assert {f"reward_{t}" for t in module.TERMS} | set(module.READOUTS) <= set(out.names)


def test_kernel_records_reject_missing_and_unknown_fields():
    with pytest.raises(ValueError, match=r"missing \['torque'.*unknown \['tork'\]"):
        pendulum_kernel.columns(force=1, tork=2, point=3, sole_pos=4, sole_x=5, sole_z=6)


def test_squat_reference_kernel_equals_numpy_reference():
    from biped_envs.tasks.teo_squat import knee_bend_reference, knee_bend_reference_compiled

    t = np.linspace(-0.5, 9.0, 1001)
    times = 0.2 + 1.9 * np.arange(4.0)
    for a, b in zip(knee_bend_reference_compiled(t, 0.8, 0.025, times, 1.6),
                    knee_bend_reference(t, 0.8, 0.025, times, 1.6)):
        assert a.tobytes() == b.tobytes()


def _random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    return q * np.sign(np.linalg.det(q))[:, None, None]


def _yaw(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.zeros(yaw.shape + (3, 3))
    r[:, 0, 0], r[:, 0, 1], r[:, 1, 0], r[:, 1, 1], r[:, 2, 2] = c, -s, s, c, 1.0
    return r


@pytest.mark.parametrize("robot", ["teo", "hoap3"])
def test_leg_ik_kernel_equals_numpy_leg_ik(robot):
    """The compiled leg IK against the NumPy expressions it replaces.

    Walking poses (upright pelvis and flat soles, each turned by a yaw; ankle 80-97 % of the reach below the
    hip): within a few ulp (``atan2``/``acos`` of LLVM vs NumPy). Random full poses from the forward kinematics
    of angles on the IK's branch: within 1e-13 rad, the round-off of the closed form amplified by the knee's
    ``acos`` near full stretch (the scalar :func:`leg_ik` and the NumPy batch differ by as much), while both
    return the drawn angles. A row's bits do not depend on the batch size, and an unreachable row gives the same
    error on both paths."""
    from biped_envs.robots.hoap3 import hoap3_leg_geometry
    from biped_envs.robots.leg_ik import leg_fk_batch, leg_ik_batch
    from biped_envs.robots.teo import teo_leg_geometry

    make = teo_leg_geometry if robot == "teo" else hoap3_leg_geometry
    rng = np.random.default_rng(3)
    n = 400
    for side in ("right", "left"):
        geom = make(side)
        # walking poses
        reach = geom.thigh + geom.shank
        ankle = np.array(geom.hip_centre) + rng.uniform([-0.2, -0.1, -0.97], [0.2, 0.1, -0.8], (n, 3)) * reach
        r0, r7 = _yaw(rng.uniform(-3.0, 3.0, n)), _yaw(rng.uniform(-3.0, 3.0, n))
        p0 = rng.normal(scale=0.3, size=(n, 3))
        p7 = p0 + np.einsum("nij,nj->ni", r0, ankle) + r7 @ np.asarray(geom.ankle_to_sole)
        compiled = leg_ik_batch(geom, (p0, r0), (p7, r7), use_kernel=True)
        plain = leg_ik_batch(geom, (p0, r0), (p7, r7), use_kernel=False)
        assert _close(compiled, plain), np.abs(compiled - plain).max()
        # random full poses
        q = rng.uniform([-0.5, -0.4, -1.0, 0.05, -0.6, -0.3], [0.5, 0.4, 0.6, 1.8, 0.6, 0.3], size=(n, 6))
        q = q[geom.shank * np.cos(q[:, 4]) + geom.thigh * np.cos(q[:, 3] + q[:, 4]) > 0.01]
        pos, rot = leg_fk_batch(geom, q)
        r0 = _random_rotations(rng, q.shape[0])
        p0 = rng.normal(scale=0.3, size=(q.shape[0], 3))
        feet = (p0 + np.einsum("nij,nj->ni", r0, pos), r0 @ rot)
        compiled = leg_ik_batch(geom, (p0, r0), feet, use_kernel=True)
        plain = leg_ik_batch(geom, (p0, r0), feet, use_kernel=False)
        assert np.abs(compiled - plain).max() < 1e-13
        assert np.abs(compiled - q).max() < 1e-9 and np.abs(plain - q).max() < 1e-9
        for k in (0, 7, q.shape[0] - 1):
            one = leg_ik_batch(geom, (p0[k], r0[k]), (feet[0][k], feet[1][k]), use_kernel=True)
            assert one.tobytes() == compiled[k:k + 1].tobytes()
        far = (feet[0].copy(), feet[1])
        far[0][5] = p0[5] + r0[5] @ (np.array(geom.hip_centre) + [0.0, 0.0, -2.0 * geom.max_reach])
        for flag in (True, False):
            with pytest.raises(ValueError, match="at row 5.*exceeds the leg's reach"):
                leg_ik_batch(geom, (p0, r0), far, use_kernel=flag)
