"""Controllers judged by what they achieve on the envs (fixed seeds), and their models by MuJoCo."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import agents  # noqa: F401
from agents.controllers.dynamics import ankle_dynamics, dip_dynamics
from agents.evaluate import evaluate
from agents.controllers.registry import controller_names
from agents.policy import Policy
from agents.registry import make_policy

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


def _ankle_closed_loop(variant: str):
    """The ankle prototype (fixed base) in MuJoCo under the model-matching policy, reference held constant.

    Returns ``(model, policy, dofs, qfrc)`` where ``qfrc(model, data, r)`` is the policy's joint torque
    (normalized action x torque limit) for the state in ``data`` and the constant reference ``r``.
    """
    env = gym.make(ANKLE)
    task = env.unwrapped.task
    model = task.model
    policy = make_policy("model-matching", env, variant=variant, a=0.8)
    dofs = np.array([model.joint(j).dofadr[0] for j in task.spec.joints])
    limits = np.asarray(task.params.torque_limits, float)

    def qfrc(data, r):
        zero = np.zeros_like(r)
        obs = np.concatenate([data.qpos[dofs], data.qvel[dofs], r, zero, zero])[None]
        action, _ = policy.predict(obs, None, np.ones(1, bool))
        return np.asarray(action[0], float) * limits

    return model, task.frame_skip, dofs, qfrc


def _closed_loop_poles(variant: str) -> np.ndarray:
    """Eigenvalues of the closed loop x' = f(x), x = [q, qd], linearised at upright by central differences of
    MuJoCo's forward dynamics with the policy's torque applied (an independent plant, not the controller's model)."""
    model, _, dofs, qfrc = _ankle_closed_loop(variant)
    d = mujoco.MjData(model)
    n = len(dofs)
    r = np.zeros(n)

    def f(x):
        d.qpos[dofs], d.qvel[dofs] = x[:n], x[n:]
        d.ctrl[:] = 0.0
        d.qfrc_applied[dofs] = qfrc(d, r)
        mujoco.mj_forward(model, d)
        return np.concatenate([d.qvel[dofs], d.qacc[dofs]])

    eps = 1e-5
    jac = np.column_stack([(f(eps * e) - f(-eps * e)) / (2 * eps) for e in np.eye(2 * n)])
    return np.linalg.eigvals(jac)


def _step_error(variant: str, seconds: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """Tracking error r - q (per control step, both joints) after a 10 deg reference step of the pitch joint
    from rest at upright (roll held at 0, so the motion stays planar), the policy applied every control step of
    the env (zero-order hold)."""
    model, skip, dofs, qfrc = _ankle_closed_loop(variant)
    d = mujoco.MjData(model)
    r = np.radians([10.0, 0.0])
    steps = int(round(seconds / (model.opt.timestep * skip)))
    err = np.empty((steps, len(dofs)))
    for k in range(steps):
        d.qfrc_applied[dofs] = qfrc(d, r)
        mujoco.mj_step(model, d, nstep=skip)
        err[k] = r - d.qpos[dofs]
    return err, np.arange(1, steps + 1) * model.opt.timestep * skip


def _peaks(x: np.ndarray) -> np.ndarray:
    """Values of the strict interior local maxima of ``x``."""
    inner = x[1:-1]
    return inner[(inner > x[:-2]) & (inner >= x[2:])]


def test_thesis_law_is_undamped():
    """Thesis eq. 2.11 (§2.3): v = r' + a (r - y) with the model-matching linearisation gives the closed loop
    y'' + a y = a r + r', poles +-j sqrt(a) on the imaginary axis: an error never decays. The computed-torque law
    v = r'' + kd e' + kp e (kd = 12, kp = 36, configs/controllers/model_matching.yaml) has poles at -kd/2 = -6.

    Checked twice against MuJoCo: the poles of the linearised closed loop, and the tracking error after a step."""
    a = 0.8
    thesis = _closed_loop_poles("thesis")
    assert np.all(np.abs(thesis.real) < 1e-3 * np.sqrt(a)), thesis
    np.testing.assert_allclose(np.sort(np.abs(thesis.imag)), np.sqrt(a), rtol=0.02)
    corrected = _closed_loop_poles("corrected")
    assert np.all(corrected.real < -5.0), corrected

    err, t = _step_error("thesis")
    peaks = _peaks(np.abs(err[:, 0]))
    assert len(peaks) >= 4, peaks  # half period pi / sqrt(a) = 3.5 s: five peaks of |e| in 20 s
    # undamped: e = r cos(sqrt(a) t), every peak of |e| at least the step's size, successive peaks within 12 % of
    # each other and none smaller than its predecessor by more than 3 %. (They grow by ~8 % per half period: the
    # torque is held over the 10 ms control step, and the lag of the held gravity cancellation is a slight
    # negative damping, (g/l) dt / 2 = 0.025 1/s.)
    assert peaks[0] > 0.95 * np.radians(10.0), peaks
    ratios = peaks[1:] / peaks[:-1]
    assert np.all((ratios > 0.97) & (ratios < 1.12)), ratios
    assert np.abs(err[:, 1]).max() < 1e-9  # roll untouched
    err_c, _ = _step_error("corrected", seconds=4.0)
    # corrected: e(t) = e0 (1 + 6 t) exp(-6 t), below 1e-6 e0 after 4 s; allow 1e-4 for the model mismatch
    assert abs(err_c[-1, 0]) < 1e-4 * np.radians(10.0), err_c[-1]


@pytest.mark.parametrize("episodes, seconds", [
    (2, 2.0),
    pytest.param(4, 8.0, marks=pytest.mark.slow),  # the thesis's 8 s (thesis §5.3)
])
def test_lqr_keeps_double_pendulum_upright_from_5_degrees(episodes, seconds):
    m = _score(DIP, "lqr", {"task": "balance", "pushes": False, "episode_seconds": seconds}, episodes=episodes)
    assert m["fall_rate"] == 0.0
    assert m["episode_length_mean"] == round(seconds * 500)  # 500 Hz control, truncated not terminated


def test_zero_torque_double_pendulum_falls():
    m = _score(DIP, "zero", {"task": "balance", "pushes": False}, episodes=2)
    assert m["fall_rate"] == 1.0


@pytest.mark.parametrize("env_id", [ANKLE, DIP])
def test_every_policy_runs_in_batches_and_follows_protocol(env_id):
    venv = gym.make_vec(env_id, num_envs=3)
    obs, _ = venv.reset(seed=1)
    for name in controller_names(env_id):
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


def _unclipped_model_matching(env):
    """The corrected law without its ZMP clip (the counterfactual of the clip)."""
    policy = make_policy("model-matching", env)
    assert policy.zmp_bounds is not None  # the clip exists for base="foot" (else this counterfactual is void)
    policy.zmp_bounds = None
    return policy


def test_zmp_aware_model_matching_keeps_free_foot_flat():
    """base="foot": the corrected law clips the ankle torques to those whose quasi-static ground reaction keeps
    the ZMP inside the sole (-toe W <= tau_pitch <= heel W, |tau_roll| <= (width/2) W), so the foot never tips.
    The same episodes without the clip: the ZMP leaves the sole and the foot tips over (a fall) in every one."""
    kwargs = {"base": "foot", "reference": "min_jerk"}
    clipped = _score(ANKLE, "model-matching", kwargs, episodes=2)
    assert clipped["fall_rate"] == 0.0
    assert clipped["zmp_margin_min_mm"] > 0.0
    assert clipped["tracking_rms_deg"] < 0.5
    free = evaluate(ANKLE, _unclipped_model_matching, episodes=2, seed=0, env_kwargs=kwargs,
                    progress=False)["result"]["metrics"]
    assert free["fall_rate"] == 1.0
    assert free["zmp_margin_min_mm"] < 0.0
    assert free["episode_length_mean"] < 0.5 * clipped["episode_length_mean"]
