"""Domain randomization (biped_envs/randomization.py): ranges read back from each row's model, the force
map of the actuators, delay, noise and pushes by their effect, ``none`` identical to no kwarg, single env ==
vector-env row, and the validation of range files."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
import yaml

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.config import ConfigError, load_yaml
from biped_envs.randomization import load_randomization

DIP = "biped_envs/DoublePendulum-v0"
TEO = "biped_envs/TEOBalance-v0"


def _write(tmp_path: Path, data: dict) -> str:
    path = tmp_path / "ranges.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _rollout(env_id: str, steps: int, seed: int, **kwargs) -> list[np.ndarray]:
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    out, rng = [obs], np.random.default_rng(3)
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-0.3, 0.3, env.action_space.shape))
        out += [obs, np.array([reward])]
        if terminated or truncated:
            break
    env.close()
    return out


def test_none_is_the_env_without_the_kwarg_and_presets_validate():
    """Cheap default-tier check: ``none`` draws nothing (bit-identical trajectory, no randomizer), the presets
    load, and a bad kwarg names what is allowed."""
    plain = _rollout(DIP, 60, 4)
    none = _rollout(DIP, 60, 4, randomization="none")
    assert all(np.array_equal(a, b) for a, b in zip(plain, none)) and len(plain) == len(none)
    env = gym.make(DIP, randomization="none")
    assert env.unwrapped.core.randomizer is None and env.unwrapped.core.sim.row_models is None
    for preset in ("mild", "strong"):
        spec = load_randomization(preset)
        assert set(spec.ranges) >= {"friction", "mass_scale", "actuator_strength", "action_delay"}
    with pytest.raises(ValueError, match="randomization='wild' is not allowed"):
        gym.make(DIP, randomization="wild")


def test_bad_range_files_raise_naming_the_key(tmp_path):
    cases = [({"frction": [0.5, 1.0]}, "unknown randomization key"),
             ({"friction": [1.0, 0.5]}, "low <= high"),
             ({"friction": [0.0, 0.5]}, "low > 0"),
             ({"mass_scale": 1.1}, "pair of numbers"),
             ({"action_delay": [0, 1.5]}, "whole control steps"),
             ({"sensor_noise": {"qdd": 0.1}}, "block 'qdd' is not known"),
             ({"sensor_noise": {"q": -0.1}}, ">= 0"),
             ({"push": {"interval": [1, 2]}}, "exactly the keys interval, velocity"),
             ({"push": {"interval": [0, 2], "velocity": [0, 1]}}, "low > 0")]
    for data, message in cases:
        with pytest.raises(ConfigError, match=message):
            load_randomization(_write(tmp_path, data))
    with pytest.raises(ValueError, match="non-positive"):
        gym.make(DIP, randomization=_write(tmp_path, {"base_mass": [-1000.0, 0.0]}))
    with pytest.raises(ValueError, match="base_body='nose' is not a body"):
        gym.make(DIP, randomization=_write(tmp_path, {"base_body": "nose", "base_mass": [0.0, 1.0]}))


@pytest.mark.parametrize("preset", ["mild", "strong"])
def test_model_parameters_lie_in_their_ranges_read_back_from_each_row_model(preset):
    ranges = load_yaml(f"randomization/{preset}.yaml")
    n = 6
    venv = gym.make_vec(TEO, num_envs=n, randomization=preset)
    _, info = venv.reset(seed=11)
    core = venv.unwrapped.core
    m0 = core.task.model
    base = core.randomizer.base_body
    assert m0.body(base).name == "torso"    # the heaviest body
    frictions = []
    for row in range(n):
        m = core.sim.model_of(row)
        assert m is not m0
        lo, hi = ranges["friction"]
        f = m.geom_friction[:, 0]
        assert np.all(f == f[0]) and lo <= f[0] <= hi and f[0] == info["randomization/friction"][row]
        frictions.append(f[0])
        massive = m0.body_mass > 0
        others = massive & (np.arange(m0.nbody) != base)
        others[0] = False
        scale = m.body_mass[others] / m0.body_mass[others]
        lo, hi = ranges["mass_scale"]
        assert np.all((scale >= lo) & (scale <= hi)) and np.all(m.body_mass[~massive] == 0)
        added = m.body_mass[base] - m0.body_mass[base] * info["randomization/mass_scale"][row][base - 1]
        lo, hi = ranges["base_mass"]
        assert lo <= added <= hi and math.isclose(added, info["randomization/base_mass"][row], abs_tol=1e-9)
        # inertia follows the mass (same radii of gyration); the subtree masses are recomputed (mj_setConst)
        np.testing.assert_allclose(m.body_inertia[massive] / m0.body_inertia[massive],
                                   np.repeat((m.body_mass[massive] / m0.body_mass[massive])[:, None], 3, 1),
                                   rtol=1e-12)
        assert math.isclose(m.body_subtreemass[0], m.body_mass.sum(), rel_tol=1e-12)
        offset = m.body_ipos[base] - m0.body_ipos[base]
        lo, hi = ranges["com_offset"]
        assert np.all((offset >= lo - 1e-15) & (offset <= hi + 1e-15))
        np.testing.assert_array_equal(np.delete(m.body_ipos, base, 0), np.delete(m0.body_ipos, base, 0))
        for key, field in (("damping_scale", "dof_damping"), ("armature_scale", "dof_armature")):
            nominal, drawn = getattr(m0, field), getattr(m, field)
            live = nominal > 0
            assert live.any()
            ratio = drawn[live] / nominal[live]
            lo, hi = ranges[key]
            assert np.all((ratio >= lo - 1e-12) & (ratio <= hi + 1e-12))
            assert np.all(drawn[~live] == 0)
        # actuator strength by its effect: the same state and ctrl give k times the nominal force
        d0, d = mujoco.MjData(m0), mujoco.MjData(m)
        for data in (d0, d):
            data.qpos[:] = m0.qpos0
            data.qpos[7:] += 0.05
            data.qvel[6:] = 0.3
            data.ctrl[:] = 0.4
        mujoco.mj_forward(m0, d0)
        mujoco.mj_forward(m, d)
        k = info["randomization/actuator_strength"][row]
        lo, hi = ranges["actuator_strength"]
        assert np.all((k >= lo) & (k <= hi))
        np.testing.assert_allclose(d.actuator_force, k * d0.actuator_force, rtol=1e-9, atol=1e-12)
        assert np.any(d0.actuator_force != 0)
        lo, hi = ranges["action_delay"]
        assert lo <= info["randomization/action_delay"][row] <= hi
    assert len(set(frictions)) == n   # drawn per row
    # a second reset draws again, from the nominal model (no drift)
    _, info2 = venv.reset()
    assert not np.array_equal(info2["randomization/friction"], info["randomization/friction"])
    venv.close()


def test_action_delay_sensor_noise_and_push_schedule_by_their_effect(tmp_path):
    """DIP's motors take the action as ctrl: with a delay of d steps the ctrl of step t is the action of step
    t - d (zero before the start). Sensor noise is the difference to the clean env of the same seed, inside
    the half widths. Pushes: interval and impulse = total mass * velocity within their ranges."""
    env = gym.make(DIP, randomization=_write(tmp_path, {"action_delay": [2, 2]}))
    env.reset(seed=0)
    sim = env.unwrapped.core.sim
    actions = [np.array([0.1, -0.2]), np.array([0.3, 0.0]), np.array([-0.4, 0.2]), np.array([0.0, 0.5])]
    ctrls = []
    for a in actions:
        env.step(a)
        ctrls.append(sim.rows[0, sim._ctrl_slice].copy())
    np.testing.assert_array_equal(ctrls[0], 0.0)
    np.testing.assert_array_equal(ctrls[1], 0.0)
    np.testing.assert_allclose(ctrls[2], actions[0])
    np.testing.assert_allclose(ctrls[3], actions[1])

    widths = {"q": 0.03, "qd": 0.3}
    noisy_env = gym.make(TEO, randomization=_write(tmp_path, {"sensor_noise": widths}))
    clean_env = gym.make(TEO)
    noisy, _ = noisy_env.reset(seed=2)
    clean, _ = clean_env.reset(seed=2)
    layout = noisy_env.unwrapped.obs_layout
    for _ in range(3):
        diff = noisy - clean
        for block, sl in layout.items():
            w = widths.get(block, 0.0)
            assert np.all(np.abs(diff[sl]) <= w)
            assert (np.count_nonzero(diff[sl]) == diff[sl].size) if w else not diff[sl].any()
        a = noisy_env.unwrapped.task.nominal_action
        noisy, *_ = noisy_env.step(a)
        clean, *_ = clean_env.step(a)

    push = {"interval": [1.0, 2.0], "velocity": [0.1, 0.3]}
    env = gym.make(DIP, randomization=_write(tmp_path, {"push": push}))
    _, info = env.reset(seed=5)
    core = env.unwrapped.core
    ps, mass = core.state.push, core.task.model.body_subtreemass[0]
    count = int(ps.count[0])
    assert count == info["randomization/push_count"] and count >= 1
    times = ps.times[0, :count]
    gaps = np.diff(np.concatenate([[0.0], times]))
    assert np.all((gaps >= 1.0) & (gaps <= 2.0)) and times[-1] < core.task.max_steps * core.task.dt
    magnitude = np.hypot(*ps.impulses[0, :count].T)
    assert np.all((magnitude >= 0.1 * mass - 1e-9) & (magnitude <= 0.3 * mass + 1e-9))
    assert math.isclose(magnitude.max(), info["randomization/push_impulse_max"])


@pytest.mark.slow
@pytest.mark.parametrize("env_id", [DIP, TEO])
def test_single_env_equals_vector_row_with_randomization(env_id):
    n, steps = 3, 80
    venv = gym.make_vec(env_id, num_envs=n, randomization="strong")
    vobs, vinfo = venv.reset(seed=21)
    envs = [gym.make(env_id, randomization="strong") for _ in range(n)]
    done = [False] * n
    for i, env in enumerate(envs):
        obs, info = env.reset(seed=21 + i)
        np.testing.assert_array_equal(obs, vobs[i])
        for key in (k for k in info if k.startswith("randomization/")):
            np.testing.assert_array_equal(info[key], vinfo[key][i])
    rng = np.random.default_rng(0)
    for _ in range(steps):
        action = rng.uniform(-0.3, 0.3, venv.action_space.shape)
        vobs, vrew, *_ = venv.step(action)
        for i, env in enumerate(envs):
            if done[i]:
                continue
            obs, reward, terminated, truncated, _ = env.step(action[i])
            np.testing.assert_array_equal(obs, vobs[i])
            assert reward == vrew[i]
            done[i] = terminated or truncated
    venv.close()


@pytest.mark.slow
def test_pickled_randomized_env_continues_bit_identically():
    import pickle

    for make in (lambda: gym.make(DIP, randomization="strong"),
                 lambda: gym.make_vec(DIP, num_envs=3, randomization="strong")):
        env = make()
        env.reset(seed=1)
        action = np.full(env.action_space.shape, 0.1)
        for _ in range(5):
            env.step(action)
        copy_ = pickle.loads(pickle.dumps(env))
        for _ in range(20):
            np.testing.assert_array_equal(env.step(action)[0], copy_.step(action)[0])
