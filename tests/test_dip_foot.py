"""The double pendulum on a free foot, the ZMP-stability reward terms and the pendulum push sweep.

* Model (docs/sources.md#double-pendulum, #teo-foot): ``base="foot"`` adds a free joint to TEO's foot
  (sole 0.245 x 0.14 m, ankle 0.070 m from the heel and 0.123 m above the sole, 3.13 kg).
* Static ZMP from the floor-contact sensor = ground projection of the CoM (Vukobratovic & Borovac 2004).
* The foot stays flat under an ankle torque well below m g d and tips over beyond it (d: CoM projection to
  the heel or the toe).
* Single env and vector env rows bit-identical with the free foot, pushes and every ZMP reward term on.
* Capture point xi = c + c_dot / omega against a finite-difference CoM velocity (Pratt et al. 2006).
* Potential-based shaping (Ng, Harada & Russell 1999): the discounted sum of F = gamma Phi(s') - Phi(s)
  telescopes to gamma^T Phi(s_T) - Phi(s_0), with Phi(terminal) = 0.
* The ZMP-clipped model-matching law bounds the DIP's ankle torque by what the sole can react.
* Push sweep on the pendulums: +-x for the sagittal DIP against m omega d.
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import physics
from biped_envs.config import load_settings
from biped_envs.robots.dip import DIP_SPEC, DIPParams, build_dip_model
from biped_envs.sim import STATE_SPEC
from biped_envs.tasks.settings import TaskSettings

DIP_ID = "biped_envs/DoublePendulum-v0"
ANKLE_ID = "biped_envs/AnklePrototype-v0"
FOOT_CFG = "envs/double_pendulum_foot.yaml"
FOOT = DIP_SPEC.feet[0]
ZMP_TERMS = ("zmp_margin", "zmp_outside", "capture_margin", "zmp_shaping")


def sensor(model: mujoco.MjModel, row: np.ndarray, name: str) -> np.ndarray:
    s = model.sensor(name)
    return row[s.adr[0]: s.adr[0] + s.dim[0]]


def test_dip_foot_model_mass_and_geometry():
    m = build_dip_model(DIPParams(base="foot"))
    fixed = build_dip_model(DIPParams())
    assert m.nq == fixed.nq + 7 and m.nv == fixed.nv + 6          # a free joint on the foot
    assert m.jnt_type[m.joint("foot_free").id] == mujoco.mjtJoint.mjJNT_FREE
    assert m.body("foot").mass[0] == pytest.approx(3.13, abs=1e-9)
    assert m.body_subtreemass[0] == pytest.approx(50.0 + 20.0 + 3.13, abs=1e-9)
    sole = m.geom("sole")
    assert 2 * sole.size[0] == pytest.approx(FOOT.length) and 2 * sole.size[1] == pytest.approx(FOOT.width)
    assert (FOOT.length, FOOT.width, FOOT.ankle_to_heel, FOOT.ankle_height) == (0.245, 0.14, 0.070, 0.123)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    ankle = d.xanchor[m.joint("ankle").id]
    heel_x = d.geom("sole").xpos[0] - sole.size[0]
    assert ankle[0] - heel_x == pytest.approx(FOOT.ankle_to_heel, abs=1e-12)
    assert ankle[2] - (d.geom("sole").xpos[2] - sole.size[2]) == pytest.approx(FOOT.ankle_height, abs=1e-12)
    assert m.geom("sole").contype and m.geom("sole").conaffinity   # the sole touches the floor


def hold_still(env, steps: int) -> dict:
    """Gravity-compensating joint torques (MuJoCo's bias forces) for ``steps`` steps; the last info."""
    core = env.unwrapped.core
    m = env.unwrapped.task.model
    scratch = mujoco.MjData(m)
    hinge = [int(m.joint(j).dofadr[0]) for j in DIP_SPEC.joints]
    gear = m.actuator_gear[[m.actuator(a).id for a in DIP_SPEC.actuators], 0]
    info = {}
    for _ in range(steps):
        mujoco.mj_setState(m, scratch, core.sim.state[0], STATE_SPEC)
        mujoco.mj_forward(m, scratch)
        _, _, terminated, _, info = env.step((scratch.qfrc_bias[hinge] / gear).astype(np.float32))
        assert not terminated
    return info


@pytest.mark.parametrize("seed", [0, 5])
def test_dip_free_foot_static_zmp_is_com_projection(seed):
    env = gym.make(DIP_ID, base="foot", task="balance", pushes=False, config=FOOT_CFG)
    env.reset(seed=seed)
    info = hold_still(env, 100)     # 1 s at 100 Hz
    task = env.unwrapped.task
    row = env.unwrapped.core.sim.sensordata[0]
    com = sensor(task.model, row, "com")
    assert np.abs(sensor(task.model, row, "com_vel")).max() < 1e-3, "not settled"
    assert info["zmp_valid"] and info["zmp_margin"] > 0
    assert np.linalg.norm(info["zmp"] - com[:2]) < 2e-3, (info["zmp"], com[:2])
    assert info["normal_force"] == pytest.approx(task.model.body_subtreemass[0] * 9.8, rel=1e-3)
    env.close()


@pytest.fixture
def upright_foot_config(pendulum_config):
    return pendulum_config(FOOT_CFG, {"free_foot_tilt_deg": 0.0})


@pytest.mark.parametrize("side", ["heel", "toe"])
def test_dip_foot_tips_beyond_mgd(side, upright_foot_config):
    """A constant ankle torque tau on the upright DIP: the ground must react it, which moves the ZMP by
    -tau / (m g) (positive tau: towards the heel). With tau = 0.6 m g d the sole stays flat for 0.1 s; with
    tau = 1.5 m g d the ZMP would leave the sole and the foot tips over (the episode ends, foot_tipped)."""
    results = {}
    for factor in (0.6, 1.5):
        env = gym.make(DIP_ID, base="foot", task="balance", pushes=False, config=upright_foot_config)
        _, info = env.reset(seed=0)
        task = env.unwrapped.task
        weight = task.model.body_subtreemass[0] * task.params.gravity
        com_x = float(info["zmp"][0])     # at rest the ZMP is the CoM projection (test above)
        if side == "heel":
            tau = factor * weight * (FOOT.ankle_to_heel + com_x)
        else:
            tau = -factor * weight * (FOOT.length - FOOT.ankle_to_heel - com_x)
        action = np.array([tau / task.params.ankle_torque_limit, 0.0], dtype=np.float32)
        tilt, tipped = 0.0, False
        for _ in range(15):               # 0.15 s
            _, _, terminated, _, info = env.step(action)
            z = env.unwrapped.core.sim.sensordata[0, task._sole_z]
            tilt = max(tilt, math.degrees(math.acos(min(1.0, z[2]))))
            if terminated:
                tipped = bool(info["foot_tipped"])
                break
        results[factor] = (tilt, tipped)
        env.close()
    assert results[0.6][1] is False and results[0.6][0] < 0.5, results
    assert results[1.5][1] is True, results


def foot_balance_config(write) -> str:
    """The ZMP-reward foot config with frequent pushes, so rows end at different times."""
    return write(FOOT_CFG, {"push": {"interval": [0.05, 0.2], "impulse": [15.0, 40.0]}, "episode_seconds": 1.0})


@pytest.mark.parametrize("env_id", [DIP_ID, ANKLE_ID])
def test_free_foot_vector_equals_single_with_zmp_rewards(env_id, pendulum_config):
    """Row i of a vector env seeded s is the single env seeded s + i, bit for bit, on the free foot, with
    pushes and every ZMP term weighted (the shaping potential is per-row state)."""
    if env_id == DIP_ID:
        kw = dict(base="foot", task="balance", config=foot_balance_config(pendulum_config))
    else:
        weights = {t: 1.0 for t in ZMP_TERMS}
        cfg = pendulum_config("envs/ankle_prototype.yaml", {"reward_weights": weights, "episode_seconds": 1.0,
                                                            "push": {"interval": [0.05, 0.2]}})
        kw = dict(base="foot", task="balance", config=cfg)
    n, seed, steps = 3, 4, 160
    venv = gym.make_vec(env_id, num_envs=n, **kw)
    envs = [gym.make(env_id, **kw) for _ in range(n)]
    rng = np.random.default_rng(1)
    acts = rng.uniform(-0.05, 0.05, size=(steps, n, 2)).astype(np.float32)
    vobs, _ = venv.reset(seed=seed)
    for i, env in enumerate(envs):
        np.testing.assert_array_equal(vobs[i], env.reset(seed=seed + i)[0])
    live = np.ones(n, dtype=bool)
    ends = [None] * n
    for t in range(steps):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(acts[t])
        for i, env in enumerate(envs):
            if not live[i]:
                continue
            obs, reward, terminated, truncated, info = env.step(acts[t, i])
            np.testing.assert_array_equal(vobs[i], obs, err_msg=f"t={t} row {i}")
            assert vrew[i] == reward, (t, i)
            for key in ("reward/zmp_shaping", "reward/capture_margin", "potential", "zmp_margin"):
                assert vinfo[key][i] == info[key], (t, i, key)
            if terminated or truncated:
                live[i] = False
                ends[i] = t
    assert any(v is not None for v in ends), "no row ended"
    venv.close()
    for env in envs:
        env.close()


def test_capture_margin_matches_finite_difference_com_velocity():
    env = gym.make(DIP_ID, base="foot", task="balance", config=FOOT_CFG)
    env.reset(seed=2)
    task = env.unwrapped.task
    m = task.model
    for _ in range(30):
        env.step(np.array([0.02, -0.1], dtype=np.float32))
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, env.unwrapped.core.sim.state[0], STATE_SPEC)
    mujoco.mj_forward(m, d)
    row = d.sensordata[None].copy()
    # second method: CoM velocity by a central difference of subtree_com along qvel
    h = 1e-6
    coms = []
    for sign in (1.0, -1.0):
        q = d.qpos.copy()
        mujoco.mj_integratePos(m, q, d.qvel, sign * h)
        d2 = mujoco.MjData(m)
        d2.qpos[:] = q
        mujoco.mj_kinematics(m, d2)
        mujoco.mj_comPos(m, d2)
        coms.append(d2.subtree_com[0].copy())
    c = d.subtree_com[0]
    cdot = (coms[0] - coms[1]) / (2 * h)
    assert np.abs(cdot[:2]).max() > 1e-3, "the CoM should be moving"
    xi = c[:2] + cdot[:2] / math.sqrt(task.params.gravity / c[2])
    sole = d.site("sole")
    heading = math.atan2(sole.xmat[3], sole.xmat[0])
    rot = np.array([[math.cos(heading), math.sin(heading)], [-math.sin(heading), math.cos(heading)]])
    local = rot @ (xi - sole.xpos[:2])
    half = np.array([FOOT.length, FOOT.width]) / 2
    inside = np.all(np.abs(local) < half)
    expected = np.min(half - np.abs(local)) if inside else -np.linalg.norm(np.maximum(np.abs(local) - half, 0.0))
    assert task.capture_margin(row)[0] == pytest.approx(expected, abs=1e-6)
    env.close()


def test_zmp_shaping_telescopes(pendulum_config):
    """sum_t gamma^t F_t = gamma^T Phi(s_T) - Phi(s_0) with Phi(s_T) = 0 at a termination; Phi(s_0) is the
    ZMP-margin kernel of the reset state."""
    gamma = 0.9
    cfg = pendulum_config(FOOT_CFG, {"shaping_gamma": gamma, "episode_seconds": 2.0})
    env = gym.make(DIP_ID, base="foot", task="balance", config=cfg)
    task = env.unwrapped.task
    w = task.weights["zmp_shaping"]
    assert w != 0.0
    _, info = env.reset(seed=3)
    phi0 = physics.zmp_kernel(np.atleast_1d(info["zmp_margin"]), task.settings.reward_scales["zmp_margin"])[0]
    total, discount, t = 0.0, 1.0, 0
    rng = np.random.default_rng(0)
    while True:
        _, _, terminated, truncated, info = env.step(rng.uniform(-0.3, 0.3, 2).astype(np.float32))
        total += discount * info["reward/zmp_shaping"] / w
        discount *= gamma
        t += 1
        if terminated or truncated:
            break
    assert terminated, "random torques should tip the foot"
    assert info["potential"] == 0.0
    assert total == pytest.approx(-phi0, abs=1e-9)   # gamma^T * 0 - Phi(s_0)
    assert phi0 > 0.5
    env.close()


def test_ablation_config_differs_only_in_zmp_weights():
    full = load_settings(TaskSettings, FOOT_CFG)
    ablation = load_settings(TaskSettings, "envs/double_pendulum_foot_ablation.yaml")
    assert all(ablation.reward_weights[t] == 0.0 for t in ZMP_TERMS)
    assert all(full.reward_weights[t] != 0.0 for t in ZMP_TERMS)
    same = {k: v for k, v in full.reward_weights.items() if k not in ZMP_TERMS}
    assert same == {k: v for k, v in ablation.reward_weights.items() if k not in ZMP_TERMS}
    assert dataclasses.replace(full, reward_weights=ablation.reward_weights) == ablation


def test_zero_weights_leave_rewards_unchanged(pendulum_config):
    """Weight 0 disables a term: the default config (ZMP extras at 0) gives the same reward as the same config
    with the capture-margin scale changed (a term that is not computed cannot matter)."""
    other = pendulum_config("envs/double_pendulum.yaml", {"reward_scales": {"capture_margin": 0.5}})
    rewards = []
    for cfg in ("envs/double_pendulum.yaml", other):
        env = gym.make(DIP_ID, base="foot", task="balance", config=cfg)
        env.reset(seed=1)
        rewards.append([env.step(np.array([0.01, 0.0], np.float32))[1] for _ in range(20)])
        env.close()
    assert rewards[0] == rewards[1]


def test_model_matching_clips_dip_ankle_torque_to_the_sole():
    from agents.registry import make_policy

    env = gym.make(DIP_ID, base="foot", task="balance")
    policy = make_policy("model-matching", env)
    low, high = policy.zmp_bounds
    weight = (50.0 + 20.0 + 3.13) * 9.8
    margin = 0.01                                      # configs/controllers/model_matching.yaml
    assert high[0] == pytest.approx((FOOT.ankle_to_heel - margin) * weight)
    assert low[0] == pytest.approx(-(FOOT.length - FOOT.ankle_to_heel - margin) * weight)
    assert np.isinf(low[1]) and np.isinf(high[1])      # the hip torque is internal
    obs, _ = env.reset(seed=0)
    obs = obs.copy()
    obs[env.unwrapped.obs_layout["q"]] = [-0.1, 0.0]    # leaning back: computed torque asks for a large ankle torque
    action, _ = policy.predict(obs)
    assert action[0] * env.unwrapped.task.params.ankle_torque_limit == pytest.approx(high[0], rel=1e-6)
    env.close()
    fixed = make_policy("model-matching", gym.make(DIP_ID, task="balance"))
    assert fixed.zmp_bounds is None


@pytest.mark.slow
def test_push_sweep_dip_directions_and_bound():
    from agents.registry import make_policy
    from agents.experiments.push_sweep import push_sweep

    result = push_sweep(DIP_ID, lambda venv: make_policy("model-matching", venv), trials=1, tol=4.0,
                        episode_seconds=2.0, push_time=0.5, max_doublings=1,
                        env_kwargs={"task": "balance", "base": "foot", "config": FOOT_CFG}, progress=False)
    rows = {r["direction"]: r for r in result["directions"]}
    assert set(rows) == {"+x", "-x"}
    env = gym.make(DIP_ID, task="balance", base="foot", config=FOOT_CFG)
    task = env.unwrapped.task
    d = mujoco.MjData(task.model)
    d.qpos[:] = task.standing_qpos
    mujoco.mj_kinematics(task.model, d)
    mujoco.mj_comPos(task.model, d)
    com = d.subtree_com[0]
    sole = d.site("sole").xpos
    mass = task.model.body_subtreemass[0]
    omega = math.sqrt(9.8 / (com[2] - sole[2]))
    toe = sole[0] + FOOT.length / 2 - com[0]
    heel = com[0] - (sole[0] - FOOT.length / 2)
    assert rows["+x"]["ankle_only_bound"] == pytest.approx(mass * omega * toe, rel=1e-9)
    assert rows["-x"]["ankle_only_bound"] == pytest.approx(mass * omega * heel, rel=1e-9)
    assert rows["-x"]["max_recoverable_impulse"] > 0.0
    env.close()


def test_model_matching_gains_per_joint():
    """kp, kd of the model-matching law: one number for every joint, or one per joint (the residual base of
    ppo-dip-balance stiffens the light trunk's hip). Equal per-joint gains act exactly as the scalar, other
    gains act differently, and a list of the wrong length is rejected by name."""
    from agents.registry import make_policy

    env = gym.make_vec(DIP_ID, num_envs=3, task="balance", base="foot", config=FOOT_CFG)
    obs, _ = env.reset(seed=[0, 1, 2])
    scalar = make_policy("model-matching", env, kp=25.0, kd=10.0).predict(obs)[0]
    per_joint = make_policy("model-matching", env, kp=[25.0, 25.0], kd=[10.0, 10.0]).predict(obs)[0]
    np.testing.assert_array_equal(scalar, per_joint)
    stiff = make_policy("model-matching", env, kp=[25.0, 400.0], kd=[10.0, 40.0]).predict(obs)[0]
    assert not np.array_equal(stiff, scalar)
    with pytest.raises(ValueError, match=r"kp=\[25.0\] must hold one gain per joint \(2\)"):
        make_policy("model-matching", env, kp=[25.0])
    env.close()
