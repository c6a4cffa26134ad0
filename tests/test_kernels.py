"""The compiled per-step kernels (:mod:`biped_envs.kernels`) against the NumPy implementations they replace.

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
from biped_envs import kernels
from biped_envs.core import MAX_JOINT_SPEED, BatchCore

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
    monkeypatch.setattr(kernels, "AVAILABLE", False)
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
    compiled = core.check_action(action)
    assert compiled.dtype == np.float64 and not np.shares_memory(compiled, action)
    monkeypatch.setattr(kernels, "AVAILABLE", False)
    plain = core.check_action(action)
    assert compiled.tobytes() == plain.tobytes()
    assert compiled.min() == -1.0 and compiled.max() == 1.0
    monkeypatch.setattr(kernels, "AVAILABLE", True)
    action[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"NaN or inf \(env 2, component 1"):
        core.check_action(action)
    env.close()
