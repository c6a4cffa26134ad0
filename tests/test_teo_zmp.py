"""TEO's three ZMPs agree: floor-contact wrenches (the env's ``zmp``), ankle JR3 F/T sensors
(``zmp_ft``) and the model-based ZMP from CoM acceleration and centroidal angular momentum
(docs/sources.md#zmp), in quiet stance, through the knee bends and after a push."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np

import agents  # noqa: F401
from agents.registry import make_policy
from biped_envs import physics

G = 9.81


def _zmps_at(task, state: np.ndarray, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(contact ZMP, model-based ZMP) at one instant: the state with the servo command ``ctrl``.

    Model-based (docs/sources.md#zmp): CoM acceleration and dL/dt of the centroidal angular momentum from a
    one-physics-step forward difference of MuJoCo's subtree linear velocity and angular momentum.
    """
    model = task.model
    d = mujoco.MjData(model)
    mujoco.mj_setState(model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    d.ctrl[:] = ctrl
    mujoco.mj_forward(model, d)
    contact = task.zmp(d.sensordata[None].copy())[0][0]
    mujoco.mj_subtreeVel(model, d)
    com, v0, l0 = d.subtree_com[1].copy(), d.subtree_linvel[1].copy(), d.subtree_angmom[1].copy()
    mujoco.mj_step(model, d)
    mujoco.mj_forward(model, d)
    mujoco.mj_subtreeVel(model, d)
    dt = model.opt.timestep
    acc, ldot = (d.subtree_linvel[1] - v0) / dt, (d.subtree_angmom[1] - l0) / dt
    mass = float(model.body_subtreemass[1])
    return contact, physics.model_zmp(com[None], acc[None], ldot[None], mass, G)[0]


def _rollout(env_id: str, policy: str, steps: int, **env_kwargs):
    env = gym.make(env_id, **env_kwargs)
    pol = make_policy(policy, env)
    obs, _ = env.reset(seed=0)
    state = None
    rows = []
    for k in range(steps):
        action, state = pol.predict(obs, state, np.array([k == 0]))
        obs, _, terminated, _, info = env.step(action)
        assert not terminated
        rows.append(info)
    env.close()
    return rows


def test_ft_zmp_equals_contact_zmp_in_stance_and_squat():
    for env_id, policy, kw in (("biped_envs/TEOBalance-v0", "balance", {}),
                               ("biped_envs/TEOSquat-v0", "squat", {}),
                               ("biped_envs/TEOBalance-v0", "balance", {"push_schedule": [0.5, 12.0, 0.0]})):
        rows = _rollout(env_id, policy, 150, **kw)
        contact = np.array([r["zmp"] for r in rows])
        ft = np.array([r["zmp_ft"] for r in rows])
        assert all(r["zmp_ft_valid"] for r in rows)
        err = np.abs(ft - contact).max()
        assert err < 1e-3, f"{env_id} {kw}: F/T vs contact ZMP differ by {1000 * err:.3f} mm"


def test_static_stance_zmp_is_com_projection():
    rows = _rollout("biped_envs/TEOBalance-v0", "balance", 150)
    last = rows[-1]
    np.testing.assert_allclose(last["zmp"], last["com"][:2], atol=2e-3)


def test_model_based_zmp_agrees_with_contact_zmp_during_squat():
    env = gym.make("biped_envs/TEOSquat-v0")
    task = env.unwrapped.task
    pol = make_policy("squat", env)
    obs, _ = env.reset(seed=0)
    state = None
    errs, spread = [], []
    for k in range(200):
        action, state = pol.predict(obs, state, np.array([k == 0]))
        if k % 10 == 5:
            contact, model_based = _zmps_at(task, env.unwrapped.core.sim.state[0].copy(), action)
            errs.append(np.abs(model_based - contact).max())
            spread.append(contact)
        obs, _, _, _, info = env.step(action)
    env.close()
    assert np.ptp(np.array(spread)[:, 0]) > 2e-3  # the ZMP does move during the bends
    print(f"model-based vs contact ZMP: max {1000 * max(errs):.3f} mm, "
          f"ZMP x range {1000 * np.ptp(np.array(spread)[:, 0]):.1f} mm")
    assert max(errs) < 1e-4, f"model-based vs contact ZMP up to {1000 * max(errs):.2f} mm"
