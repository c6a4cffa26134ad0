"""Physics of the pendulum platforms against closed forms (docs/sources.md#single-pendulum, #double-pendulum, #zmp).

* Ankle prototype: masses, geometry and damping against ``ANKLE_SPEC.published`` / docs/sources.md#ankle-prototype;
  the MuJoCo model linearized at upright equals x2' = (g/l) x1 - (k/m) x2 + T/(m l^2) per plane;
  static ZMP = ground projection of the CoM (clamped foot on its force plate, free foot on the floor).
* Double pendulum: the MuJoCo linearization (relative hip joint) mapped to absolute angles and
  generalized forces equals the A, B of thesis eq. 2.18 (``linear_model``) for default and other parameters;
  open-loop eigenvalues +-8.55, +-3.03 1/s.
* Both: diverging physics terminates with ``info["physics_error"]`` and finite observations.

Linearizations are central finite differences of MuJoCo's continuous-time ``qacc`` (mj_forward),
with the generalized forces applied through ``qfrc_applied``.
"""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.platforms import make_ankle_task, make_dip_task
from biped_envs.robots.ankle import ANKLE_SPEC, AnkleParams, build_ankle_model
from biped_envs.robots.dip import (DIP_SPEC, JOINT_TO_ABSOLUTE, TORQUE_TO_GENERALIZED, DIPParams,
                                   build_dip_model, linear_model)
from biped_envs.sim import STATE_SPEC

ANKLE_ID = "biped_envs/AnklePrototype-v0"
DIP_ID = "biped_envs/DoublePendulum-v0"
PUB = ANKLE_SPEC.published
RTOL = 1e-3


def linearize(model: mujoco.MjModel, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d qacc/d q, d qacc/d qdot, d qacc/d qfrc) at qpos0, qvel = 0 (hinge-only models)."""
    assert model.nq == model.nv
    d = mujoco.MjData(model)
    nv = model.nv
    zero = np.zeros(nv)

    def qacc(q, v, f):
        d.qpos[:] = model.qpos0 + q
        d.qvel[:] = v
        d.qfrc_applied[:] = f
        d.ctrl[:] = 0.0
        mujoco.mj_forward(model, d)
        return d.qacc.copy()

    jac = [np.zeros((nv, nv)) for _ in range(3)]
    for j in range(nv):
        e = np.zeros(nv)
        e[j] = eps
        for k, args in enumerate(((e, zero, zero), (zero, e, zero), (zero, zero, e))):
            plus = qacc(*args)
            minus = qacc(*[-x for x in args])
            jac[k][:, j] = (plus - minus) / (2 * eps)
    return jac[0], jac[1], jac[2]


def assert_rel(actual, expected, what: str, rtol: float = RTOL) -> None:
    """Entrywise relative error below rtol; exact zeros of ``expected`` to rtol * max|expected|."""
    expected = np.asarray(expected, dtype=float)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * 1e-3 * np.abs(expected).max(),
                               err_msg=what)


def dof(model: mujoco.MjModel, joint: str) -> int:
    return int(model.joint(joint).dofadr[0])


def sensor(model: mujoco.MjModel, data_row: np.ndarray, name: str) -> np.ndarray:
    s = model.sensor(name)
    return data_row[s.adr[0]: s.adr[0] + s.dim[0]]


# ================================================================= ankle: data sheet
def test_ankle_masses_match_published():
    m = build_ankle_model(AnkleParams())
    assert m.body("pendulum").mass[0] == pytest.approx(PUB["mass"], abs=1e-12)
    assert m.body("foot").mass[0] == pytest.approx(PUB["foot_mass"], abs=1e-12)
    # everything else (the small pitch cross link) is negligible
    total = float(m.body_subtreemass[0])
    assert total == pytest.approx(PUB["mass"] + PUB["foot_mass"], abs=0.011)
    assert PUB["mass"] == 10.0 and PUB["foot_mass"] == 3.13 and PUB["height"] == 1.0


@pytest.mark.parametrize("params", [AnkleParams(), AnkleParams(mass=7.5, length=0.8, friction=0.3)],
                         ids=["default", "custom"])
def test_ankle_geometry_and_damping(params):
    m = build_ankle_model(params)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    foot = ANKLE_SPEC.feet[0]
    pitch, roll = m.joint("ankle_pitch").id, m.joint("ankle_roll").id
    np.testing.assert_allclose(d.xaxis[pitch], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(d.xaxis[roll], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(d.xanchor[pitch], d.xanchor[roll], atol=1e-12)  # axes intersect
    axis = d.xanchor[pitch]
    # pendulum CoM l above the ankle axes
    np.testing.assert_allclose(d.xipos[m.body("pendulum").id] - axis, [0, 0, params.length], atol=1e-12)
    # sole: site on the sole plane, the box's bottom face, 0.245 x 0.14, ankle 0.070 from the heel
    sole_site = d.site_xpos[m.site(foot.sole_site).id]
    g = m.geom("sole").id
    half = m.geom_size[g]
    centre = d.geom_xpos[g]
    assert centre[2] - half[2] == pytest.approx(sole_site[2], abs=1e-12)
    assert axis[2] - sole_site[2] == pytest.approx(PUB["ankle_height"], abs=1e-12)
    assert 2 * half[0] == pytest.approx(PUB["sole_length"], abs=1e-12)
    assert 2 * half[1] == pytest.approx(PUB["sole_width"], abs=1e-12)
    assert axis[0] - (centre[0] - half[0]) == pytest.approx(PUB["ankle_to_heel"], abs=1e-12)
    np.testing.assert_allclose(sole_site[:2], centre[:2], atol=1e-12)
    assert (foot.length, foot.width, foot.ankle_to_heel, foot.ankle_height) == (
        PUB["sole_length"], PUB["sole_width"], PUB["ankle_to_heel"], PUB["ankle_height"])
    # friction force k l thetadot at the tip == joint damping k l^2
    for j in ANKLE_SPEC.joints:
        assert m.dof_damping[dof(m, j)] == pytest.approx(params.friction * params.length ** 2, rel=1e-12)
    # torque actuators: tau = limit * ctrl
    for a, limit in zip(ANKLE_SPEC.actuators, params.torque_limits):
        assert m.actuator(a).gear[0] == pytest.approx(limit)
    assert m.opt.gravity[2] == pytest.approx(-params.gravity)


# ============================================================ ankle: linearization
@pytest.mark.parametrize("params", [AnkleParams(), AnkleParams(mass=7.5, length=0.8, friction=0.3, gravity=9.81)],
                         ids=["default", "custom"])
def test_ankle_linearization_matches_spec(params):
    """docs/sources.md#single-pendulum per plane: x2' = (g/l) x1 - (k/m) x2 + T/(m l^2), planes decoupled at upright."""
    m = build_ankle_model(params)
    dq, dv, df = linearize(m)
    g, length, k, mass = params.gravity, params.length, params.friction, params.mass
    assert_rel(dq, np.eye(2) * g / length, "d qacc / d q  (g/l)")
    assert_rel(dv, -np.eye(2) * k / mass, "d qacc / d qdot  (-k/m)")
    assert_rel(df, np.eye(2) / (mass * length ** 2), "d qacc / d T  (1/(m l^2))")


def test_ankle_actuator_gain_through_ctrl():
    params = AnkleParams()
    m = build_ankle_model(params)
    d = mujoco.MjData(m)
    eps = 1e-3
    cols = []
    for j in range(m.nu):
        acc = []
        for s in (1, -1):
            d.qpos[:] = m.qpos0
            d.qvel[:] = 0
            d.ctrl[:] = 0
            d.ctrl[j] = s * eps
            mujoco.mj_forward(m, d)
            acc.append(d.qacc.copy())
        cols.append((acc[0] - acc[1]) / (2 * eps))
    expect = np.diag(params.torque_limits) / (params.mass * params.length ** 2)
    assert_rel(np.array(cols).T, expect, "d qacc / d ctrl")


# ============================================================== ankle: static ZMP
def held_static(model: mujoco.MjModel, qpos: np.ndarray) -> mujoco.MjData:
    """Forward pass with generalized forces that cancel the bias forces (qacc = 0)."""
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    mujoco.mj_forward(model, d)
    d.qfrc_applied[:] = d.qfrc_bias
    mujoco.mj_forward(model, d)
    np.testing.assert_allclose(d.qacc, 0.0, atol=1e-9)
    return d


@pytest.mark.parametrize("tilt", [(0.0, 0.0), (0.1, 0.0), (0.0, -0.08), (-0.12, 0.09), (0.2, 0.15)])
def test_ankle_static_zmp_fixed_base_is_com_projection(tilt):
    task = make_ankle_task()
    m = task.model
    q = m.qpos0.copy()
    q[m.joint("ankle_pitch").qposadr[0]], q[m.joint("ankle_roll").qposadr[0]] = tilt
    d = held_static(m, q)
    zmp, valid, margin, fz = task.zmp(d.sensordata[None].copy())
    com = sensor(m, d.sensordata, "com")
    np.testing.assert_allclose(com, d.subtree_com[m.body("foot").id], atol=1e-12)
    assert valid[0]
    assert np.linalg.norm(zmp[0] - com[:2]) < 1e-6, (zmp[0], com[:2])
    assert fz[0] == pytest.approx(m.body_subtreemass[0] * task.params.gravity, rel=1e-9)
    # the margin is the distance to the nearest sole edge (positive inside)
    sole = sensor(m, d.sensordata, "sole_pos")
    local = zmp[0] - sole[:2]
    edge = min(ANKLE_SPEC.feet[0].length / 2 - abs(local[0]), ANKLE_SPEC.feet[0].width / 2 - abs(local[1]))
    if edge > 0:
        assert margin[0] == pytest.approx(edge, abs=1e-9)
    else:
        assert margin[0] <= 0.0


def test_dip_static_zmp_fixed_base_is_com_projection():
    task = make_dip_task()
    m = task.model
    q = m.qpos0.copy()
    q[m.joint("ankle").qposadr[0]], q[m.joint("hip").qposadr[0]] = 0.05, -0.2
    d = held_static(m, q)
    zmp, valid, margin, fz = task.zmp(d.sensordata[None].copy())
    com = sensor(m, d.sensordata, "com")
    assert valid[0]
    assert np.linalg.norm(zmp[0] - com[:2]) < 1e-6, (zmp[0], com[:2])
    assert fz[0] == pytest.approx(m.body_subtreemass[0] * task.params.gravity, rel=1e-9)


@pytest.mark.parametrize("seed", [0, 3])
def test_ankle_static_zmp_free_foot_after_settling(seed):
    """base="foot": the foot stands on the floor; the ankle motors hold the pendulum still
    (gravity compensation); after settling the contact-sensor ZMP is the CoM projection."""
    env = gym.make(ANKLE_ID, base="foot")
    core = env.unwrapped.core
    m = env.unwrapped.task.model
    scratch = mujoco.MjData(m)
    hinge = [dof(m, j) for j in ANKLE_SPEC.joints]
    gear = m.actuator_gear[[m.actuator(a).id for a in ANKLE_SPEC.actuators], 0]
    env.reset(seed=seed)
    for _ in range(100):  # 1 s
        mujoco.mj_setState(m, scratch, core.sim.state[0], STATE_SPEC)
        mujoco.mj_forward(m, scratch)
        action = (scratch.qfrc_bias[hinge] / gear).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
    com = sensor(m, core.sim.sensordata[0], "com")
    assert np.abs(obs[env.unwrapped.obs_layout["qd"]]).max() < 1e-3, "not settled"
    assert info["zmp_valid"] and info["zmp_margin"] > 0
    assert np.linalg.norm(info["zmp"] - com[:2]) < 2e-3, (info["zmp"], com[:2])
    assert info["normal_force"] == pytest.approx(m.body_subtreemass[0] * 9.8, rel=1e-3)
    env.close()


# ================================================================ double pendulum
def dip_absolute_linearization(params: DIPParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MuJoCo linearization in the absolute angles of thesis eq. 2.18: (A without damping, B, damping block)."""
    m = build_dip_model(params)
    order = [dof(m, j) for j in DIP_SPEC.joints]
    dq, dv, df = (x[np.ix_(order, order)] for x in linearize(m))
    t = JOINT_TO_ABSOLUTE              # theta = T q
    t_inv = np.linalg.inv(t)
    gq = t @ dq @ t_inv                # theta'' = T q'', q = T^-1 theta
    dvel = t @ dv @ t_inv
    # generalized forces u on theta: joint torques tau = T^T u (u = TORQUE_TO_GENERALIZED tau)
    np.testing.assert_allclose(TORQUE_TO_GENERALIZED, np.linalg.inv(t).T, atol=1e-15)
    bu = t @ df @ t.T
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    a[np.ix_([1, 3], [0, 2])] = gq
    b = np.zeros((4, 2))
    b[[1, 3]] = bu
    return a, b, dvel


DIP_CASES = [DIPParams(), DIPParams(m1=40.0, l1=0.9, m2=25.0, l2=0.3),
             DIPParams(m1=60.0, l1=1.1, m2=10.0, l2=0.5, friction=0.5, gravity=9.81)]


@pytest.mark.parametrize("params", DIP_CASES, ids=["default", "m40-25", "m60-10"])
def test_dip_linearization_matches_linear_model(params):
    a, b, dvel = dip_absolute_linearization(params)
    a_ref, b_ref = linear_model(params)
    assert_rel(a, a_ref, "A (thesis eq. 2.18)")
    assert_rel(b, b_ref, "B (thesis eq. 2.18)")
    # damping k at each relative joint: theta'' gets -B_theta T^-T diag(k) T^-1 theta'
    t_inv = np.linalg.inv(JOINT_TO_ABSOLUTE)
    expect = -b_ref[[1, 3]] @ t_inv.T @ (params.friction * np.eye(2)) @ t_inv
    assert_rel(dvel, expect, "damping block")


def test_dip_open_loop_eigenvalues():
    params = DIPParams()
    a, _, _ = dip_absolute_linearization(params)
    eig = np.sort(np.linalg.eigvals(a).real)
    expect = np.array([-DIP_SPEC.published["eig_fast"], -DIP_SPEC.published["eig_slow"],
                       DIP_SPEC.published["eig_slow"], DIP_SPEC.published["eig_fast"]])
    np.testing.assert_allclose(eig, expect, rtol=0.01)
    np.testing.assert_allclose(np.abs(np.linalg.eigvals(a).imag), 0.0, atol=1e-9)
    # the published numbers themselves follow from linear_model
    ref = np.sort(np.linalg.eigvals(linear_model(params)[0]).real)
    np.testing.assert_allclose(ref, [-8.55, -3.03, 3.03, 8.55], rtol=0.01)


def test_dip_masses_and_lengths():
    for params in DIP_CASES:
        m = build_dip_model(params)
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        ankle, hip = m.joint("ankle").id, m.joint("hip").id
        assert m.body("link1").mass[0] == pytest.approx(params.m1)
        assert m.body("link2").mass[0] == pytest.approx(params.m2)
        np.testing.assert_allclose(d.xanchor[hip] - d.xanchor[ankle], [0, 0, params.l1], atol=1e-12)
        np.testing.assert_allclose(d.xipos[m.body("link1").id] - d.xanchor[ankle], [0, 0, params.l1], atol=1e-12)
        np.testing.assert_allclose(d.xipos[m.body("link2").id] - d.xanchor[hip], [0, 0, params.l2], atol=1e-12)
        for j in DIP_SPEC.joints:
            assert m.dof_damping[dof(m, j)] == pytest.approx(params.friction)


# ============================================================ diverging physics
PHYSICS_CASES = [
    (ANKLE_ID, {"gravity": 1e6}),        # speeds beyond MAX_JOINT_SPEED within one control step
    (ANKLE_ID, {"gravity": 1e9}),        # MuJoCo resets the data itself (clock jumps back)
    (DIP_ID, {"gravity": 1e6}),
    (DIP_ID, {"gravity": 1e9}),
    (DIP_ID, {"m1": 1e-3, "m2": 1e-3, "l2": 0.01}),  # tiny masses, full torque: qvel explodes
]


def check_error_step(obs, reward, terminated, truncated, info, last_obs):
    assert info["physics_error"] is True
    assert terminated and not truncated
    assert np.isfinite(obs).all()
    np.testing.assert_array_equal(obs, last_obs)  # the last finite observation
    assert reward == 0.0
    for key, value in info.items():
        if key.startswith("reward/"):
            assert value == 0.0, key
    assert np.isfinite(info["zmp"]).all() and np.isfinite(info["zmp_margin"])


@pytest.mark.parametrize("env_id,kwargs", PHYSICS_CASES)
def test_bad_physics_terminates_with_physics_error(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    last, _ = env.reset(seed=0)
    full = np.ones(env.action_space.shape, dtype=np.float32)
    for t in range(50):
        step = env.step(full)
        if step[4]["physics_error"]:
            check_error_step(*step, last_obs=last)
            break
        assert np.isfinite(step[0]).all()
        assert not step[2], f"terminated at {t} without a physics error"
        last = step[0]
    else:
        pytest.fail(f"{kwargs}: no physics error in 50 steps")
    # the env is usable after a reset
    obs, info = env.reset(seed=1)
    assert np.isfinite(obs).all() and info["physics_error"] is False
    env.close()


@pytest.mark.parametrize("env_id", [ANKLE_ID, DIP_ID])
def test_nan_state_terminates_with_physics_error_and_recovers(env_id, monkeypatch):
    env = gym.make(env_id)
    sim = env.unwrapped.core.sim
    original = sim.step
    calls = {"n": 0}

    def step_then_corrupt(ctrl):
        original(ctrl)
        calls["n"] += 1
        if calls["n"] == 3:
            sim.state[:, sim.qvel_slice] = np.nan
            sim.sensordata[:] = np.nan

    monkeypatch.setattr(sim, "step", step_then_corrupt)
    obs, _ = env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(2):
        obs, *_ , info = env.step(zero)
        assert not info["physics_error"]
    check_error_step(*env.step(zero), last_obs=obs)
    obs, info = env.reset(seed=0)
    assert np.isfinite(obs).all()
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(zero)
        assert not info["physics_error"] and np.isfinite(obs).all() and math.isfinite(reward)
    env.close()


@pytest.mark.parametrize("env_id", [ANKLE_ID, DIP_ID])
def test_vector_row_physics_error_is_isolated(env_id, monkeypatch):
    """A diverging row ends alone; the other rows go on bit-identical to single envs."""
    venv = gym.make_vec(env_id, num_envs=3)
    sim = venv.core.sim
    original = sim.step
    calls = {"n": 0}

    def step_then_corrupt(ctrl):
        original(ctrl)
        calls["n"] += 1
        if calls["n"] == 2:
            sim.state[1, sim.qvel_slice] = np.inf

    monkeypatch.setattr(sim, "step", step_then_corrupt)
    singles = [gym.make(env_id) for _ in range(3)]
    vobs, _ = venv.reset(seed=4)
    for i in (0, 2):
        singles[i].reset(seed=4 + i)
    rng = np.random.default_rng(0)
    stale = None
    for t in range(4):
        a = rng.uniform(-0.3, 0.3, venv.action_space.shape).astype(np.float32)
        prev = vobs.copy()
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        assert np.isfinite(vobs).all()
        for i in (0, 2):
            o, r, *_ = singles[i].step(a[i])
            np.testing.assert_array_equal(vobs[i], o)
            assert vrew[i] == r
        if t == 1:
            np.testing.assert_array_equal(vinfo["physics_error"], [False, True, False])
            np.testing.assert_array_equal(vterm, [False, True, False])
            np.testing.assert_array_equal(vobs[1], prev[1])
            assert vrew[1] == 0.0
        if t == 2:  # NEXT_STEP: row 1 is reset now; that reset must not report a physics error
            assert not vterm[1] and vrew[1] == 0.0
            assert np.isfinite(vobs[1]).all()
            stale = bool(vinfo["physics_error"][1])
    venv.close()
    for e in singles:
        e.close()
    assert not stale, "the NEXT_STEP autoreset call reports the reset row's stale physics_error again"
