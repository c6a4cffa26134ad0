"""``biped reproduce paper-torso [--robot hoap3|teo] [--com-height M]``: the torso-emulator paper as a walking
experiment.

Source: B. Mohamed, F. Gravez, F. B. Ouezdou, "Emulation of the Human Torso Dynamic Effects During Walking Gait",
IEEE RO-MAN workshop (Laboratoire de Robotique de Paris).  The paper embeds a walking manikin's 13-DOF upper body at
O, measures its wrench on the lower limbs (Fig. 3), finds ``Mx = k1 Fz`` (k1 > 0) and ``Mz = k2 Fx`` (k2 < 0)
(eqs. 1-2), shows that RR and RPP mechanisms reproduce only some components (Figs. 5, 7) and that the RPPP of
Fig. 8 / Table 3 reproduces all six (Figs. 9-10) with joint motions periodic in the gait (Fig. 11).

Here, with the robot's walking env (``servo_interpolation`` :data:`SERVO_INTERPOLATION` in every walk) and the
``zmp-preview`` policy (paper axes throughout the report: x walking
direction, y vertical, z lateral, :mod:`biped_envs.torso_wrench`):

1. **Measure**: walk with ``torso="full"`` and the gait-synchronized upper-body motion
   (``upper_body_motion="gait"``: arm swing, trunk motion); the waist's 6-axis sensor gives the wrench of the
   pelvis on the upper body at O, in the pelvis frame (:func:`biped_envs.robots.torso.waist_wrench`), read at
   every physics step by replaying each control step bitwise (:func:`_physics_steps`): the values the
   simulation computed, of which the env's read-out after a control step is the last.
2. **Couplings**: least-squares ``Mx = k1 Fz + c1`` and ``Mz = k2 Fx + c2`` with R^2 (:func:`fit_couplings`).
3. **Inverse problem**: the measured wrench contains the pelvis' own motion carrying the upper body; the emulator
   on the same pelvis carries that part itself, so its joints must produce the rest: the paper's fixed-base
   wrench.  The upper body is embedded at O on a fixed base and animated with the joints recorded in the walk
   (:func:`fixed_base_wrench`, inverse dynamics).  The RPPP's four inputs (the paper's My, Fx, Fy, Fz) are
   reproduced exactly when the emulator's CoM and vertical angular momentum follow the upper body's (the GSE's
   first integrals, :func:`rppp_inverse_momentum`; no double integration of a force, so no drift over the whole
   walk); periodicity is checked over the steady gait cycles.
4. **Replay**: the same walk with ``torso="emulator"`` on those trajectories (``emulator_trajectory``) and with
   ``torso="rigid"``; the emulator's measured wrench against the full torso's, per component RMS error as a
   fraction of the full torso's range (Figs. 9-10); pelvis trajectory and ZMP of the three options.  Also both
   torsos moved along the full walk's recorded pelvis motion (:func:`moving_base_wrench`), which compares the
   mechanisms without the closed-loop walks' own difference; the closed-loop comparison without the samples
   within :data:`IMPACT_WINDOW` of any touch-down (the impacts' spikes, shifted by the walks' touch-down
   timing); and the full torso's walk again with its gait-motion amplitudes changed by :data:`PERTURBATION`,
   the closed loop's own sensitivity to a negligible change of the upper body's motion.
5. **Negative results**: RR (inputs My, Mz) and RPP (inputs My, Fy, Fz) with the paper's Tables 1-2 scaled to the
   robot like the emulator (masses x M / 54 kg, lengths x a / 0.35 m, inertias x both), on the same target:
   per-component relative RMS error (:func:`reproduction_errors`).

Writes ``report.md``, ``results.json`` (``metrics``: ``k1``, ``k2``, ``r2_k1``, ``r2_k2``, ``rel_rms_Fx`` ..
``rel_rms_Mz``, ``zmp_diff_rms_mm``, ...), ``emulator_trajectory.npz`` and PNG figures.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from .plots import save_figure

ROBOTS: dict[str, str] = {"hoap3": "biped_envs/HOAP3Walk-v0", "teo": "biped_envs/TEOWalk-v0"}
#: paper-axes component names (the report's columns)
PAPER_NAMES: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: the RPPP's GSE inputs (the paper's section 4.3) and the components its couplings carry
INPUTS: tuple[str, ...] = ("Fx", "Fy", "Fz", "My")
COUPLED: tuple[str, ...] = ("Mx", "Mz")
TARGET_REL_RMS = 0.10
#: the walks' ``servo_interpolation`` (all of them, so the torso options are compared under one servo model):
#: the position-servo targets ramp over each control step instead of a 100 Hz staircase that rings the pelvis
#: (:class:`biped_envs.tasks.walk.WalkSettings`)
SERVO_INTERPOLATION = "linear"
#: ``torque_scale`` (every joint's torque limit x this) of the second comparison, with the legs unsaturated.  At
#: the robots' own limits (the comparison's walks) TEO's ``zmp-preview`` walks drive its hip yaws into their
#: limits (about a fifth of the physics steps), and so do HOAP-3's below its walking height
#: (:func:`walk_kwargs`); at x 3 no servo of either robot comes near its limit (each walk's peak force / limit is
#: reported).
UNSATURATED_TORQUE_SCALE = 3.0
#: samples before this time (s) are left out of every wrench comparison: the reset's settling, while the servos
#: pick up the robot's weight from their unloaded start (the report gives each component's range with and without)
SETTLE_S = 0.25
#: a servo counts as at its limit from this fraction of its force range on
SATURATION_FRACTION = 1.0 - 1e-9
#: half-width (s) of the windows around touch-downs left out by the impact-excluded comparison
IMPACT_WINDOW = 0.05
#: relative change of the full torso's gait-motion amplitudes in the closed-loop sensitivity walk
PERTURBATION = 5e-4


def walk_kwargs(robot: str, com_height: float | None = None) -> dict[str, Any]:
    """The env kwargs every walk of ``robot``'s experiment adds to its walking env's defaults.

    HOAP-3 walks at the height of the package's thesis walk (``biped reproduce thesis-hoap3-walk``,
    :func:`agents.reproduce_walk.walking_height`: the highest CoM height on a 2.5 mm grid whose pattern keeps both
    knees bent >= 20 deg, 0.28 m), where no actuator of any torso's walk reaches its torque limit.  HOAP3Walk's
    default 0.27 m (kept for the shipped walking agent) bends the knees more: the full torso's walk holds them at
    their 4.5 N m peak torque (manual Table 6.5-1) in about a seventh of its physics steps, and the clipping
    differs between the torsos.  TEO walks at its env's default.  ``com_height`` (m) replaces either choice.
    """
    from biped_envs.validation import check_choice, check_positive

    check_choice("robot", robot, tuple(ROBOTS))
    if com_height is not None:
        check_positive("com_height", com_height)
        return {"com_height": float(com_height)}
    if robot == "hoap3":
        from .reproduce_walk import walking_height
        return {"com_height": walking_height()[0]}
    return {}


def fixed_base_wrench(model: Any, start_qpos: np.ndarray, qpos: np.ndarray, dt: float,
                      joints: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The upper body embedded on a fixed base and animated with the recorded ``joints`` of ``qpos`` (N, nq):
    the paper's section 2 procedure.  The robot hangs 1 m above the floor at ``start_qpos`` (pelvis upright,
    unturned) with the pelvis held still; the joints' velocities and accelerations are central differences of
    the record (one-sided at the ends).

    Returns:
        ``(wrench (N, 6), com (N, 3), ang_mom_z (N,))``: the waist wrench sensor at O after inverse dynamics
        (``mj_inverse``; pelvis frame, package axes), the upper body's CoM relative to O and its angular
        momentum about the vertical through O, ``L_O = L_G + (c - O) x M v_G`` (``mj_subtreeVel``).
    """
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, waist_wrench

    data = mujoco.MjData(model)
    adr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
    dof = np.array([model.jnt_dofadr[model.joint(j).id] for j in joints])
    root = int(model.jnt_qposadr[model.joint("root").id])
    q = qpos[:, adr]
    qd = np.gradient(q, dt, axis=0)
    qdd = np.gradient(qd, dt, axis=0)
    out = np.empty((q.shape[0], 6))
    com = np.empty((q.shape[0], 3))
    lz = np.empty(q.shape[0])
    site = model.site(WRENCH_SITE)
    body = int(site.bodyid[0])
    mass = float(model.body_subtreemass[body])
    base = start_qpos.copy()
    base[root + 2] += 1.0
    for k in range(q.shape[0]):
        data.qpos[:] = base
        data.qpos[adr] = q[k]
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        data.qvel[dof] = qd[k]
        data.qacc[dof] = qdd[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        mujoco.mj_subtreeVel(model, data)
        out[k] = waist_wrench(model, data)
        r = data.subtree_com[body] - data.site_xpos[site.id]
        com[k] = r
        lz[k] = data.subtree_angmom[body][2] + mass * (r[0] * data.subtree_linvel[body][1]
                                                      - r[1] * data.subtree_linvel[body][0])
    return out, com, lz


def moving_base_wrench(model: Any, qpos: np.ndarray, dt: float) -> np.ndarray:
    """(N, 6) waist wrench (pelvis frame, package axes) of ``model`` moved kinematically along ``qpos`` (N, nq),
    pelvis included: velocities by ``mj_differentiatePos`` between the neighbouring samples (central, one-sided
    at the ends), accelerations by central differences of those, then inverse dynamics (``mj_inverse``).  The
    waist wrench depends only on the upper body's motion, so two torsos moved on the same pelvis motion compare
    without the walk's own divergence."""
    import mujoco

    from biped_envs.robots.torso import waist_wrench

    n = qpos.shape[0]
    qvel = np.empty((n, model.nv))
    for k in range(n):
        lo, hi = max(k - 1, 0), min(k + 1, n - 1)
        mujoco.mj_differentiatePos(model, qvel[k], (hi - lo) * dt, qpos[lo], qpos[hi])
    qacc = np.gradient(qvel, dt, axis=0)
    data = mujoco.MjData(model)
    out = np.empty((n, 6))
    for k in range(n):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        out[k] = waist_wrench(model, data)
    return out


def instant_base_wrench(model: Any, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> np.ndarray:
    """(N, 6) waist wrench (pelvis frame, package axes) by inverse dynamics (``mj_inverse``) at the given
    states and accelerations, e.g. a walk's instantaneous ones (impacts included, unlike the smoothing
    finite differences of :func:`moving_base_wrench`)."""
    import mujoco

    from biped_envs.robots.torso import waist_wrench

    data = mujoco.MjData(model)
    out = np.empty((qpos.shape[0], 6))
    for k in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        out[k] = waist_wrench(model, data)
    return out


def _transfer_state(source: Any, target: Any, state: tuple[np.ndarray, np.ndarray, np.ndarray],
                    extra: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> tuple[np.ndarray, ...]:
    """(qpos, qvel, qacc) of ``target`` from ``state`` of ``source`` as :func:`_transfer_qpos`, velocities and
    accelerations too (``extra``: name -> (q, qd, qdd), each (N,))."""
    import mujoco

    qpos, qvel, qacc = state
    n = qpos.shape[0]
    out = (np.tile(target.qpos0, (n, 1)), np.zeros((n, target.nv)), np.zeros((n, target.nv)))
    for j in range(target.njnt):
        name = target.joint(j).name
        width, dofs = {0: (7, 6), 1: (4, 3)}.get(int(target.jnt_type[j]), (1, 1))
        a, d = int(target.jnt_qposadr[j]), int(target.jnt_dofadr[j])
        if name in extra:
            for arr, x, col in zip(out, extra[name], (a, d, d)):
                arr[:, col] = x
        elif mujoco.mj_name2id(source, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0:
            b, e = int(source.jnt_qposadr[source.joint(name).id]), int(source.jnt_dofadr[source.joint(name).id])
            out[0][:, a:a + width] = qpos[:, b:b + width]
            out[1][:, d:d + dofs] = qvel[:, e:e + dofs]
            out[2][:, d:d + dofs] = qacc[:, e:e + dofs]
    return out


def _transfer_qpos(source: Any, target: Any, qpos: np.ndarray, extra: dict[str, np.ndarray]) -> np.ndarray:
    """(N, target.nq) qpos of ``target``: the joints both models share from ``qpos`` (of ``source``), the
    joints of ``extra`` (name -> (N,)) from it, the rest at ``target.qpos0``."""
    import mujoco

    out = np.tile(target.qpos0, (qpos.shape[0], 1))
    for j in range(target.njnt):
        name = target.joint(j).name
        width = {0: 7, 1: 4}.get(int(target.jnt_type[j]), 1)
        a = int(target.jnt_qposadr[j])
        if name in extra:
            out[:, a] = extra[name]
        elif mujoco.mj_name2id(source, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0:
            b = int(source.jnt_qposadr[source.joint(name).id])
            out[:, a:a + width] = qpos[:, b:b + width]
    return out


def _physics_steps(model: Any, data: Any, before: np.ndarray, after: np.ndarray, frame_skip: int,
                   ramp_from: np.ndarray | None = None, ramped: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The waist sensor and the state at every physics step of one control step: ``wrench`` (frame_skip, 6,
    pelvis frame, package axes), ``qpos``, ``qvel`` (the state each ``mj_step`` started from), ``qacc`` (its
    forward pass's acceleration, which ``mj_step`` leaves in ``data``) and ``force_ratio`` (frame_skip, nu: each
    force-limited actuator's |force| / limit, 0 for the others).

    The control step is replayed from the integration state ``before`` with the controls (and applied wrenches)
    of ``after`` (the state the env reached: :data:`biped_envs.sim.ROW_SPEC` carries the ctrl it stepped with),
    ``mj_step`` by ``mj_step`` as the single-row sim steps it (with ``servo_interpolation="linear"``, the ramped
    actuators' ctrl of each physics step from ``ramp_from``, :func:`biped_envs.sim.ramped_controls`).  After each
    ``mj_step`` the sensors hold the values of that step's forward pass, i.e. what the simulation computed at
    the state it stepped from with the ctrl it stepped with: the 6-axis sensor read at the physics rate.  Its
    last sample is what the env's ``sensordata`` holds after the control step (:mod:`biped_envs.sim`).

    Raises:
        RuntimeError: the replay does not end bitwise in ``after`` (the replay is not the env's step).
    """
    import mujoco

    from biped_envs.robots.torso import waist_wrench
    from biped_envs.sim import CONTROL_SPEC, ROW_SPEC, ramped_controls

    mujoco.mj_setState(model, data, after, ROW_SPEC)
    controls = np.empty(mujoco.mj_stateSize(model, CONTROL_SPEC))
    mujoco.mj_getState(model, data, controls, CONTROL_SPEC)
    ctrl = np.tile(data.ctrl, (frame_skip, 1))
    if ramp_from is not None:
        ctrl = ramped_controls(ramp_from[None], data.ctrl[None], ramped, frame_skip)[:, 0]
    mujoco.mj_setState(model, data, before, ROW_SPEC)
    mujoco.mj_setState(model, data, controls, CONTROL_SPEC)
    out = {"wrench": np.empty((frame_skip, 6)), "qpos": np.empty((frame_skip, model.nq)),
           "qvel": np.empty((frame_skip, model.nv)), "qacc": np.empty((frame_skip, model.nv)),
           "force_ratio": np.zeros((frame_skip, model.nu))}
    limited = model.actuator_forcelimited.astype(bool)
    limit = np.abs(model.actuator_forcerange[limited]).max(axis=1)
    for k in range(frame_skip):
        data.ctrl[:] = ctrl[k]
        out["qpos"][k], out["qvel"][k] = data.qpos, data.qvel
        mujoco.mj_step(model, data)
        out["wrench"][k], out["qacc"][k] = waist_wrench(model, data), data.qacc
        out["force_ratio"][k, limited] = np.abs(data.actuator_force[limited]) / limit
    end = np.empty_like(after)
    mujoco.mj_getState(model, data, end, ROW_SPEC)
    if not np.array_equal(end, after):
        raise RuntimeError("the physics-step replay of a control step does not reproduce the env's step "
                           f"(max state difference {np.max(np.abs(end - after)):.3g})")
    return out


def _tick_forward_wrench(model: Any, data: Any, row: np.ndarray) -> np.ndarray:
    """The waist wrench of a forward pass at the integrated state ``row`` with the ctrl the control step ended
    with: a (state, ctrl) pair the simulation never computes (its next forward pass already has the next ctrl,
    its last one the state before), kept as a diagnostic of the position servos' sensitivity to it (a stiff
    servo that follows a ramp loses ``kp qd h`` of force when its target stops for one physics step h)."""
    import mujoco

    from biped_envs.robots.torso import waist_wrench
    from biped_envs.sim import ROW_SPEC

    mujoco.mj_setState(model, data, row, ROW_SPEC)
    mujoco.mj_forward(model, data)
    return waist_wrench(model, data)


def walk(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """One ``zmp-preview`` episode (``servo_interpolation`` :data:`SERVO_INTERPOLATION` unless ``env_kwargs`` say
    otherwise).

    Per physics step (:func:`_physics_steps`; M = N x frame_skip samples): ``wrench`` (M, 6; pelvis frame,
    package axes), ``t_wrench`` (M,: the time of the state each sample was computed at), ``qpos_phys``,
    ``qvel_phys``, ``qacc_phys``; ``saturation``: the share of physics steps with an actuator at its force limit
    (:data:`SATURATION_FRACTION`), the peak |force| / limit and each saturating actuator's share.  Per control
    step (N): ``t``, ``qpos`` and the pelvis position at the tick,
    ``zmp`` and ``zmp_ref``, the feet's normal forces (the env's read-outs), the emulator's joint positions if it
    has them, and ``wrench_tick_forward`` (:func:`_tick_forward_wrench`).  ``touch_downs``: the times a foot's
    normal force rises from zero (touch-downs and contact bounces)."""
    import gymnasium as gym
    import mujoco

    from agents.policy import make_policy
    from biped_envs.robots.torso import EMULATOR_JOINTS

    env = gym.make(env_id, reset_noise_deg=0.0, **{"servo_interpolation": SERVO_INTERPOLATION, **env_kwargs})
    task = env.unwrapped.task
    sim = env.unwrapped.core.sim
    model = task.model
    data = mujoco.MjData(model)
    policy = make_policy("zmp-preview", env)
    pelvis = model.body("pelvis").id
    emu = [model.joint(j).id for j in EMULATOR_JOINTS if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) >= 0]
    keys = ("t", "wrench_tick_forward", "qpos", "pelvis", "zmp", "zmp_ref", "q_emulator", "foot_force")
    rec: dict[str, list] = {k: [] for k in keys}
    steps: list[dict[str, np.ndarray]] = []
    replay = mujoco.MjData(model)
    obs, _ = env.reset(seed=0)
    start, info, terminated = True, {}, False
    while True:
        action, _ = policy.predict(obs, None, np.array([start]))
        start = False
        before = sim.rows[0].copy()
        ramp_from = env.unwrapped.core.state.prev_ctrl[0].copy() if task.ramped_actuators is not None else None
        obs, _, terminated, truncated, info = env.step(action)
        steps.append(_physics_steps(model, replay, before, sim.rows[0], sim.frame_skip, ramp_from,
                                    task.ramped_actuators))
        rec["wrench_tick_forward"].append(_tick_forward_wrench(model, data, sim.rows[0]))  # data: that state
        rec["qpos"].append(data.qpos.copy())
        rec["t"].append(data.time)
        rec["pelvis"].append(data.xpos[pelvis].copy())
        rec["zmp"].append(np.asarray(info["zmp"], float).copy())
        rec["zmp_ref"].append(np.asarray(info["zmp_reference"], float).copy())
        rec["q_emulator"].append(data.qpos[model.jnt_qposadr[emu]].copy() if emu else np.zeros(0))
        rec["foot_force"].append(np.asarray(info["normal_force"], float).copy())
        if terminated or truncated:
            break
    out: dict[str, Any] = {k: np.asarray(v) for k, v in rec.items()}
    for key, name in (("wrench", "wrench"), ("qpos", "qpos_phys"), ("qvel", "qvel_phys"), ("qacc", "qacc_phys")):
        out[name] = np.concatenate([s[key] for s in steps])
    ratio = np.concatenate([s["force_ratio"] for s in steps])
    at_limit = ratio >= SATURATION_FRACTION
    out["saturation"] = {"at_limit_fraction": float(at_limit.any(axis=1).mean()),
                         "peak_force_ratio": float(ratio.max()),
                         "actuators": {model.actuator(i).name: float(at_limit[:, i].mean())
                                       for i in np.flatnonzero(at_limit.any(axis=0))}}
    h = float(model.opt.timestep)
    out["t_wrench"] = (out["t"][:, None] - task.dt + h * np.arange(sim.frame_skip)[None, :]).ravel()
    err = out["zmp"] - out["zmp_ref"]
    loaded = out["foot_force"] > 0.0  # N, per foot
    out["touch_downs"] = out["t"][np.flatnonzero((loaded[1:] & ~loaded[:-1]).any(axis=1)) + 1]
    out.update({"fell": bool(terminated), "steps_completed": int(info["steps_completed"]),
                "plan_steps": int(task.plan.n_steps), "dt": task.dt, "frame_skip": sim.frame_skip,
                "gait_period": 2.0 * (task.settings.single_support + task.settings.double_support),
                "zmp_rms_mm": float(1000 * np.sqrt(np.mean(np.sum(err ** 2, axis=1)))), "task": task,
                "first_touch_down": float(task.plan.touch_down[2]), "last_touch_down": float(task.plan.touch_down[-1])})
    env.close()
    return out


def _check_walk(name: str, env_id: str, w: dict[str, Any]) -> None:
    if w["fell"] or w["steps_completed"] < w["plan_steps"]:
        raise RuntimeError(f"{env_id} with {name} did not complete its walk (fell={w['fell']}, steps "
                           f"{w['steps_completed']} of {w['plan_steps']}, t={w['t'][-1]:.2f} s): the torso analysis "
                           "needs a complete zmp-preview walk of this robot")


def _emulator_inertia(env_id: str, torso: str = "emulator") -> Any:
    """The emulator's mass properties about O at q = 0 (:func:`biped_envs.robots.torso.upper_body_inertia` of its
    waist body's subtree): mass, rest CoM ``(dx, dy, a)`` and inertia, from which its RPPP parameters follow
    (``torso="rigid"``: the lumped upper body's, the same quantities of the upper body at its nominal pose)."""
    import gymnasium as gym
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, upper_body_inertia

    env = gym.make(env_id, torso=torso)
    model = env.unwrapped.task.model
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    waist = model.body(int(model.site(WRENCH_SITE).bodyid[0])).name
    inertia = upper_body_inertia(model, data, waist)
    env.close()
    return inertia


def _released_at_start(task: Any) -> list[float]:
    """Diagonal of the upper body's :func:`biped_envs.robots.torso.released_inertia` at O in ``task``'s start
    stance: released inertia about x, y, z (kg m^2), then released mass along x, y, z (kg)."""
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, released_inertia

    model = task.model
    data = mujoco.MjData(model)
    data.qpos[:] = task.start_qpos
    waist = model.body(int(model.site(WRENCH_SITE).bodyid[0])).name
    return np.diag(released_inertia(model, data, waist)).tolist()


def _turning_inertia(env_id: str) -> float:
    """The RPPP's yaw inertia I (the GSE's): the inertia of the turning bodies (platform and sliders, the
    subtree of ``torso_platform``) about the yaw axis at q = 0, from the emulator's model."""
    import gymnasium as gym
    import mujoco

    from biped_envs.robots.torso import upper_body_inertia

    env = gym.make(env_id, torso="emulator")
    model = env.unwrapped.task.model
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    turning = float(upper_body_inertia(model, data, "torso_platform").inertia[2, 2])
    env.close()
    return turning


def _rel_rms(model: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Per column RMS(model - target) / (max - min of target)."""
    return _rel_rms_kept(model, target, slice(None))


def _rel_rms_kept(model: np.ndarray, target: np.ndarray, keep: np.ndarray | slice) -> np.ndarray:
    """Per column RMS(model - target) over the samples ``keep`` / the range of all of ``target``."""
    span = target.max(axis=0) - target.min(axis=0)
    return np.sqrt(np.mean((model - target)[keep] ** 2, axis=0)) / np.where(span > 0, span, 1.0)


def _impact_excluded(t: np.ndarray, *touch_downs: np.ndarray, window: float = IMPACT_WINDOW) -> np.ndarray:
    """Mask of the samples ``t`` farther than ``window`` from every touch-down time of every walk."""
    keep = np.ones(t.size, dtype=bool)
    for td in touch_downs:
        for x in td:
            keep &= np.abs(t - x) > window
    return keep


def _touch_down_shift_ms(reference: np.ndarray, other: np.ndarray) -> float:
    """Mean |time| (ms) from each touch-down of ``reference`` to the nearest one of ``other``."""
    if reference.size == 0 or other.size == 0:
        return float("nan")
    return float(1000 * np.mean(np.min(np.abs(reference[:, None] - other[None, :]), axis=1)))


def _coupling_residuals(w_paper: np.ndarray) -> dict[str, float]:
    """RMS residual of each coupling line over the coupled component's range (paper axes)."""
    out = {}
    for name, (xi, yi) in (("Mx", (2, 3)), ("Mz", (0, 5))):
        x, y = w_paper[:, xi], w_paper[:, yi]
        a = np.stack([x, np.ones_like(x)], axis=1)
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        out[name] = float(np.sqrt(np.mean((y - a @ coef) ** 2)) / (y.max() - y.min()))
    return out


def scaled_mechanisms(mass: float, a: float) -> dict[str, Any]:
    """The paper's RR (Table 1) and RPP (Table 2) scaled like the emulator: masses x ``mass`` / 54 kg, lengths x
    ``a`` / 0.35 m, inertias x both (mass x length^2); the RPPP as the emulator's own parameters."""
    from biped_envs.torso_wrench import RPPParams, RRParams

    mu, lam = mass / 54.0, a / 0.35
    rr, rpp = RRParams(), RPPParams()
    return {
        "RR": RRParams(a=rr.a * lam, b=rr.b * lam, m12=rr.m12 * mu, m3=rr.m3 * mu, i2z=rr.i2z * mu * lam ** 2,
                       i3=tuple(v * mu * lam ** 2 for v in rr.i3)),
        "RPP": RPPParams(a=rpp.a * lam, m12=rpp.m12 * mu, m3=rpp.m3 * mu, m4=rpp.m4 * mu,
                         inertia=rpp.inertia * mu * lam ** 2),
    }


def _periodicity(q: np.ndarray, t: np.ndarray, period: float, t0: float, t1: float) -> list[float]:
    """Per joint: max |q(t + T) - q(t)| over the steady cycles [t0, t1 - T], over the joint's range there."""
    dt = float(t[1] - t[0])
    shift = int(round(period / dt))
    sel = np.flatnonzero((t >= t0) & (t + period <= t1))
    diff = np.abs(q[sel + shift] - q[sel]).max(axis=0)
    span = q[sel[0]:sel[-1] + shift + 1].max(axis=0) - q[sel[0]:sel[-1] + shift + 1].min(axis=0)
    return (diff / np.where(span > 0, span, 1.0)).tolist()


def _solve_emulator(full: dict[str, Any], body: Any, params: Any) -> tuple[Any, np.ndarray]:
    """The inverse problem for the walk ``full`` (:func:`walk` with ``torso="full"``): the upper body embedded at O
    on a fixed base and animated with its recorded joints (:func:`fixed_base_wrench`, the paper's section 2), and
    the RPPP joint trajectories (``params``) whose CoM and vertical angular momentum follow the upper body's
    (:func:`biped_envs.torso_wrench.rppp_inverse_momentum`; ``body``: the emulator's mass properties at rest).

    Returns:
        ``(solution, fixed-base target wrench (N, 6))``: an :class:`biped_envs.torso_wrench.InverseSolution` at
        the walk's control steps.
    """
    from biped_envs.torso_wrench import InverseSolution, rppp_inverse_momentum

    task, dt = full["task"], full["dt"]
    model = task.model
    upper = tuple(model.joint(j).name for j in range(model.njnt)
                  if model.joint(j).name != "root" and model.joint(j).name not in task.joints)
    target, com, lz = fixed_base_wrench(model, task.start_qpos, full["qpos"], dt, upper)
    q = rppp_inverse_momentum(com - body.com, lz, dt, params)
    qd = np.gradient(q, dt, axis=0)
    return InverseSolution(q, qd, np.gradient(qd, dt, axis=0), np.zeros(4)), target


def _settle_start(dt: float, frame_skip: int) -> tuple[int, int]:
    """``(control step, physics step)`` index of the first sample after :data:`SETTLE_S` (the reset's settling)."""
    j0 = int(np.ceil(SETTLE_S / dt - 1e-9))
    return j0, j0 * frame_skip


def _torso_walks(env_id: str, body: Any, params: Any, label: str = "",
                 **env_kwargs: Any) -> tuple[dict, Any, np.ndarray, dict, dict]:
    """The three torsos' walks of one condition (``env_kwargs`` on top of each walk's): the full torso with its
    gait motion, the emulator on the trajectory solved from that walk (:func:`_solve_emulator`) and the rigid
    torso; each must complete its plan (``label`` names the condition in the error).

    Returns:
        ``(full walk, solution, fixed-base target wrench, emulator walk, rigid walk)``.
    """
    full = walk(env_id, {"torso": "full", "upper_body_motion": "gait", **env_kwargs})
    _check_walk(f"torso='full'{label}", env_id, full)
    sol, target = _solve_emulator(full, body, params)
    emu = walk(env_id, {"torso": "emulator", **env_kwargs,
                        "emulator_trajectory": {"t": full["t"], "q": sol.q, "qd": sol.qd, "qdd": sol.qdd}})
    _check_walk(f"torso='emulator'{label}", env_id, emu)
    rigid = walk(env_id, {"torso": "rigid", **env_kwargs})
    _check_walk(f"torso='rigid'{label}", env_id, rigid)
    return full, sol, target, emu, rigid


def _unsaturated_comparison(env_id: str, body: Any, params: Any, **env_kwargs: Any) -> tuple[
        dict, dict, dict, np.ndarray, np.ndarray, dict[str, float]]:
    """The comparison again with every torque limit x :data:`UNSATURATED_TORQUE_SCALE` (:func:`_torso_walks`; on
    ``env_kwargs``),
    and in paper axes the emulator's relative RMS error (all samples after the settling, and without the
    touch-down windows) and the full walk's coupling residuals.

    Returns:
        ``(full walk, emulator walk, rigid walk, rel_rms (6,), rel_rms without the touch-downs (6,), residuals)``.
    """
    from biped_envs.torso_wrench import package_to_paper

    full, _, _, emu, rigid = _torso_walks(env_id, body, params, " (raised torque limits)",
                                          **{**env_kwargs, "torque_scale": UNSATURATED_TORQUE_SCALE})
    ph = slice(_settle_start(full["dt"], full["frame_skip"])[1], min(len(full["wrench"]), len(emu["wrench"])))
    w_full, w_emu = package_to_paper(full["wrench"][ph]), package_to_paper(emu["wrench"][ph])
    keep = _impact_excluded(full["t_wrench"][ph], full["touch_downs"], emu["touch_downs"])
    return (full, emu, rigid, _rel_rms(w_emu, w_full), _rel_rms_kept(w_emu, w_full, keep),
            _coupling_residuals(w_full))


def paper_torso(out: Path, progress: bool = True, robot: str = "hoap3", com_height: float | None = None) -> Path:
    """Run the experiment (module docstring) for ``robot`` (``"hoap3"`` or ``"teo"``) and write the report; every
    walk on :func:`walk_kwargs` (``com_height`` in m: the walks' CoM height instead of the robot's choice)."""
    from biped_envs.robots.torso import EMULATOR_JOINTS
    from biped_envs.torso_wrench import (RPPPParams, fit_couplings, mechanism_wrench, package_to_paper,
                                         reproduction_errors)

    from .reproduce import _write

    base = walk_kwargs(robot, com_height)  # checks robot and com_height
    env_id = ROBOTS[robot]
    out.mkdir(parents=True, exist_ok=True)
    say = print if progress else (lambda *a, **k: None)

    body = _emulator_inertia(env_id)
    lumped = _emulator_inertia(env_id, "rigid")
    inertia_diff = float(np.max(np.abs(body.inertia - lumped.inertia)) / np.max(np.abs(lumped.inertia)))
    a = float(body.com[2])
    # the emulator's own parameters: masses and rest CoM as scaled, I = its turning inertia about the yaw axis
    dx, dy = float(body.com[0]), float(body.com[1])
    params = dataclasses.replace(RPPPParams.scaled(body.mass, a, (dx, dy)), inertia=_turning_inertia(env_id))
    say(f"[paper-torso] {env_id}: walk with torso='full' and the gait motion of the upper body; the fixed-base "
        "target and the emulator's trajectories; replay with torso='emulator' on them, and torso='rigid'")
    full, sol, target, emu, rigid = _torso_walks(env_id, body, params, **base)
    dt = full["dt"]
    w_full = full["wrench"]
    task = full["task"]
    model = task.model
    couplings_fixed = fit_couplings(target)
    w_fixed = mechanism_wrench("RPPP", sol.q, sol.qd, sol.qdd, params)
    t = full["t"]
    period = full["gait_period"]
    periodic = _periodicity(sol.q, t, period, full["first_touch_down"] + period, full["last_touch_down"] - period)
    traj = {"t": t, "q": sol.q, "qd": sol.qd, "qdd": sol.qdd}
    np.savez(out / "emulator_trajectory.npz", **traj)
    # the closed loop's own sensitivity: the full torso again, its gait-motion amplitudes changed by 0.05 %
    say("[paper-torso] sensitivity: torso='full' with the gait-motion amplitudes x (1 + 5e-4)")
    amplitudes = {f"{k}_deg": v * (1.0 + PERTURBATION) for k, v in task.torso_options.amplitudes_deg.items()}
    perturbed = walk(env_id, {"torso": "full", "upper_body_motion": "gait", **base, **amplitudes})
    _check_walk("torso='full' (perturbed)", env_id, perturbed)
    say(f"[paper-torso] torque limits x {UNSATURATED_TORQUE_SCALE:g} (legs unsaturated): torso='full', the "
        "emulator, torso='rigid'")
    unsat_full, unsat_emu, unsat_rigid, rel_unsat, rel_unsat_excl, residual_unsat = _unsaturated_comparison(
        env_id, body, params, **base)
    # the waist sensor at every physics step (M samples; walk()), the walks' common length
    n_phys = min(len(x["wrench"]) for x in (full, emu, rigid, perturbed))
    fs = full["frame_skip"]
    n = n_phys // fs  # control steps
    j0, i0 = _settle_start(dt, fs)  # the first control / physics step after the reset's settling
    ph, tk = slice(i0, n_phys), slice(j0, n)  # physics-step and control-step samples compared
    t_w = full["t_wrench"][ph]
    paper_full = package_to_paper(w_full[ph])
    couplings = fit_couplings(w_full[ph])
    paper_emu = package_to_paper(emu["wrench"][ph])
    paper_rigid = package_to_paper(rigid["wrench"][ph])
    rel = _rel_rms(paper_emu, paper_full)
    rel_rigid = _rel_rms(paper_rigid, paper_full)
    rel_perturbed = _rel_rms(package_to_paper(perturbed["wrench"][ph]), paper_full)
    whole = package_to_paper(w_full[:n_phys])
    range_with_settling = whole.max(axis=0) - whole.min(axis=0)
    span = paper_full.max(axis=0) - paper_full.min(axis=0)
    keep = _impact_excluded(t_w, full["touch_downs"], emu["touch_downs"])
    keep_rigid = _impact_excluded(t_w, full["touch_downs"], rigid["touch_downs"])
    rel_excl = _rel_rms_kept(paper_emu, paper_full, keep)
    rel_excl_rigid = _rel_rms_kept(paper_rigid, paper_full, keep_rigid)
    # the diagnostic: both walks' wrench from a forward pass at each tick's state with the ctrl it ended with
    tick_full = package_to_paper(full["wrench_tick_forward"][tk])
    rel_tick = _rel_rms(package_to_paper(emu["wrench_tick_forward"][tk]), tick_full)
    residual_tick = _coupling_residuals(tick_full)
    couplings_tick = fit_couplings(full["wrench_tick_forward"][tk])
    # how far the tick's forward pass lies off the sensor's next physics step, against the sensor's own steps
    next_step = package_to_paper(w_full[(j0 + 1) * fs:n_phys:fs])
    tick_offset = np.sqrt(np.mean((tick_full[:len(next_step)] - next_step) ** 2, axis=0)) / span
    step_jump = np.sqrt(np.mean(np.diff(paper_full, axis=0) ** 2, axis=0)) / span
    tracking = np.sqrt(np.mean((emu["q_emulator"][:n] - sol.q[:n]) ** 2, axis=0))
    rel_fixed = _rel_rms(package_to_paper(w_fixed), package_to_paper(target))
    residual = _coupling_residuals(paper_full)
    # the same comparison on one pelvis motion: the full walk's, both torsos moved along it (inverse dynamics)
    same_full = moving_base_wrench(model, full["qpos"], dt)
    emu_model, rigid_model = emu["task"].model, rigid["task"].model
    same_emu = moving_base_wrench(emu_model, _transfer_qpos(model, emu_model, full["qpos"], dict(
        zip(EMULATOR_JOINTS, sol.q.T))), dt)
    same_rigid = moving_base_wrench(rigid_model, _transfer_qpos(model, rigid_model, full["qpos"], {}), dt)
    rel_same = _rel_rms(package_to_paper(same_emu[j0:]), package_to_paper(same_full[j0:]))
    rel_same_rigid = _rel_rms(package_to_paper(same_rigid[j0:]), package_to_paper(same_full[j0:]))
    # the same with the walk's instantaneous state at every physics step (impacts included), against the sensor;
    # the emulator's joints on its solved trajectory, interpolated to the physics steps
    state = (full["qpos_phys"][ph], full["qvel_phys"][ph], full["qacc_phys"][ph])
    emu_joints = {j: tuple(np.interp(t_w, t, x[:, i]) for x in (sol.q, sol.qd, sol.qdd))
                  for i, j in enumerate(EMULATOR_JOINTS)}
    inst_emu = instant_base_wrench(emu_model, *_transfer_state(model, emu_model, state, emu_joints))
    inst_rigid = instant_base_wrench(rigid_model, *_transfer_state(model, rigid_model, state, {}))
    inst_full = instant_base_wrench(model, *state)
    rel_inst = _rel_rms(package_to_paper(inst_emu), paper_full)
    rel_inst_rigid = _rel_rms(package_to_paper(inst_rigid), paper_full)
    inverse_check = float(np.max(np.abs(inst_full - w_full[ph])) / np.max(span))

    released = {name: _released_at_start(w["task"]) for name, w in (("full", full), ("emulator", emu))}

    def yaw_mrad(w: dict, k: int) -> float:
        """The pelvis yaw (mrad) of walk ``w`` at control step ``k`` (the plan walks straight: yaw 0)."""
        a = int(w["task"].model.jnt_qposadr[w["task"].model.joint("root").id]) + 3
        qw, qx, qy, qz = w["qpos"][k, a:a + 4]
        return float(1000 * np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))

    def heading_mrad(x: dict, ref: dict) -> float:
        """|pelvis yaw difference| (mrad) at the walks' last common control step."""
        k = min(len(x["qpos"]), len(ref["qpos"])) - 1
        return abs(yaw_mrad(x, k) - yaw_mrad(ref, k))

    def diff_mm(x: dict, ref: dict, key: str) -> float:
        k = min(len(x[key]), len(ref[key]))
        d = x[key][:k] - ref[key][:k]
        return float(1000 * np.sqrt(np.mean(np.sum(d ** 2, axis=1))))

    unsat = f"torque_scale {UNSATURATED_TORQUE_SCALE:g}"
    lower = {name: {"zmp_rms_mm": x["zmp_rms_mm"], "zmp_diff_rms_mm": diff_mm(x, ref, "zmp"),
                    "pelvis_diff_rms_mm": diff_mm(x, ref, "pelvis"), "steps_completed": x["steps_completed"],
                    "touch_down_shift_ms": _touch_down_shift_ms(ref["touch_downs"], x["touch_downs"]),
                    "heading_diff_end_mrad": heading_mrad(x, ref), "heading_end_mrad": yaw_mrad(x, -1),
                    "at_limit_fraction": x["saturation"]["at_limit_fraction"],
                    "peak_force_ratio": x["saturation"]["peak_force_ratio"]}
             for name, x, ref in (("full", full, full), ("full, perturbed", perturbed, full), ("rigid", rigid, full),
                                  ("emulator", emu, full), (f"full, {unsat}", unsat_full, unsat_full),
                                  (f"rigid, {unsat}", unsat_rigid, unsat_full),
                                  (f"emulator, {unsat}", unsat_emu, unsat_full))}

    # negative results: RR and RPP (scaled Tables 1-2) and the RPPP on the same fixed-base target
    mech = scaled_mechanisms(body.mass, a)
    mech["RPPP"] = params
    k0 = int(round((full["first_touch_down"] + period) / dt))  # whole steady gait cycles: a periodic window
    cycles = max(1, int((full["last_touch_down"] - period - k0 * dt) // period))
    window = slice(k0, k0 + int(round(cycles * period / dt)))
    # RR and RPP by their GSE (periodic); the RPPP's row is its first-integral solution below (the replayed one).
    # A mechanism without a bounded periodic solution reproduces none of its inputs: its row is None, the reason
    # in ``unsolved``
    from biped_envs.torso_wrench import COMPONENTS, PAPER_COMPONENT, NoPeriodicSolution
    table: dict[str, dict[str, float] | None] = {}
    unsolved: dict[str, str] = {}
    for m in ("RR", "RPP"):
        try:
            comps = reproduction_errors(target[window], dt, m, mech[m], centred=True)[0]
        except NoPeriodicSolution as err:
            table[m], unsolved[m] = None, str(err)
            continue
        table[m] = {PAPER_COMPONENT[c][0]: v for c, v in comps.items()}
    # the emulator's own row: its first-integral solution (the one replayed) over the same window
    fixed_c, target_c = (x[window] - x[window].mean(axis=0) for x in (w_fixed, target))
    err = np.sqrt(np.mean((fixed_c - target_c) ** 2, axis=0)) / np.maximum(target_c.std(axis=0), 1e-12)
    table["RPPP"] = {PAPER_COMPONENT[c][0]: float(e) for c, e in zip(COMPONENTS, err)}

    metrics: dict[str, Any] = {
        "k1": couplings["k1"], "k2": couplings["k2"], "r2_k1": couplings["r2_k1"], "r2_k2": couplings["r2_k2"],
        **{f"rel_rms_{c}": float(v) for c, v in zip(PAPER_NAMES, rel)},
        "zmp_diff_rms_mm": lower["emulator"]["zmp_diff_rms_mm"],
        "zmp_rms_mm_full": full["zmp_rms_mm"], "zmp_rms_mm_emulator": emu["zmp_rms_mm"],
        "zmp_diff_rms_mm_rigid": lower["rigid"]["zmp_diff_rms_mm"],
        "pelvis_diff_rms_mm_emulator": lower["emulator"]["pelvis_diff_rms_mm"],
        "pelvis_diff_rms_mm_rigid": lower["rigid"]["pelvis_diff_rms_mm"],
        **{f"rel_rms_rigid_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_rigid)},
        **{f"rel_rms_impact_excluded_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_excl)},
        **{f"rel_rms_rigid_impact_excluded_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_excl_rigid)},
        **{f"rel_rms_full_perturbed_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_perturbed)},
        **{f"rel_rms_tick_forward_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_tick)},
        **{f"tick_forward_offset_{c}": float(v) for c, v in zip(PAPER_NAMES, tick_offset)},
        **{f"physics_step_jump_{c}": float(v) for c, v in zip(PAPER_NAMES, step_jump)},
        **{f"rel_rms_unsaturated_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_unsat)},
        **{f"rel_rms_unsaturated_impact_excluded_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_unsat_excl)},
        **{f"coupling_residual_unsaturated_{c}": v for c, v in residual_unsat.items()},
        "zmp_diff_rms_mm_unsaturated": lower[f"emulator, {unsat}"]["zmp_diff_rms_mm"],
        "zmp_rms_mm_full_unsaturated": unsat_full["zmp_rms_mm"],
        "touch_down_shift_ms_unsaturated": lower[f"emulator, {unsat}"]["touch_down_shift_ms"],
        "unsaturated_torque_scale": UNSATURATED_TORQUE_SCALE,
        "saturation": {name: w["saturation"] for name, w in (
            ("full", full), ("emulator", emu), ("rigid", rigid), ("full, perturbed", perturbed),
            (f"full, {unsat}", unsat_full), (f"rigid, {unsat}", unsat_rigid), (f"emulator, {unsat}", unsat_emu))},
        "impact_window_s": IMPACT_WINDOW, "impact_excluded_kept_fraction": float(keep.mean()),
        "pelvis_diff_rms_mm_full_perturbed": lower["full, perturbed"]["pelvis_diff_rms_mm"],
        "touch_down_shift_ms_emulator": lower["emulator"]["touch_down_shift_ms"],
        "touch_down_shift_ms_rigid": lower["rigid"]["touch_down_shift_ms"],
        "touch_down_shift_ms_full_perturbed": lower["full, perturbed"]["touch_down_shift_ms"],
        "emulator_tracking_rms": dict(zip(EMULATOR_JOINTS, tracking.tolist())),
        **{f"rel_rms_fixed_base_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_fixed)},
        **{f"rel_rms_same_base_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_same)},
        **{f"rel_rms_same_base_rigid_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_same_rigid)},
        **{f"rel_rms_same_base_instant_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_inst)},
        **{f"rel_rms_same_base_instant_rigid_{c}": float(v) for c, v in zip(PAPER_NAMES, rel_inst_rigid)},
        **{f"coupling_residual_{c}": v for c, v in residual.items()},
        **{f"coupling_residual_tick_forward_{c}": v for c, v in residual_tick.items()},
        **{f"{k}_tick_forward": v for k, v in couplings_tick.items()},
        "inverse_dynamics_check": inverse_check, "physics_step_s": float(t_w[1] - t_w[0]),
        "settle_s": SETTLE_S, "range": dict(zip(PAPER_NAMES, span.tolist())),
        "range_with_settling": dict(zip(PAPER_NAMES, range_with_settling.tolist())),
        "periodicity": dict(zip(EMULATOR_JOINTS, periodic)),
        "joint_span": dict(zip(EMULATOR_JOINTS, (sol.q.max(axis=0) - sol.q.min(axis=0)).tolist())),
        **{f"{k}_fixed_base": v for k, v in couplings_fixed.items()},
        "upper_body_mass_kg": body.mass, "emulator_a_m": a,
        "waist_inertia_max_rel_diff": inertia_diff,
        **{f"released_inertia_{name}": v for name, v in released.items()},
        "composite_inertia": [*np.diag(lumped.inertia).tolist(), *([lumped.mass] * 3)],
        "steps_completed": full["steps_completed"], "com_height_m": float(task.settings.com_height),
        "reproduction_unsolved": unsolved,
    }
    targets = {}
    for label, prefix, res in (("walk", "rel_rms_", residual), ("same_base", "rel_rms_same_base_", residual),
                               ("unsaturated_walk", "rel_rms_unsaturated_", residual_unsat)):
        targets.update({f"{label}_{c}_le_10pct": bool(metrics[prefix + c] <= TARGET_REL_RMS) for c in INPUTS})
        targets.update({f"{label}_{c}_within_coupling_residual": bool(metrics[prefix + c] <= res[c])
                        for c in COUPLED})
    targets.update({
        "zmp_diff_below_tracking_error": bool(metrics["zmp_diff_rms_mm"] < full["zmp_rms_mm"]),
        "k1_positive": bool(couplings["k1"] > 0), "k2_negative": bool(couplings["k2"] < 0),
    })
    metrics["targets"] = targets
    figures = _figures(out, t_w, paper_full, paper_emu, paper_rigid, sol, full, emu, rigid, couplings, n)
    body_md = _report(env_id, metrics, lower, table, couplings, residual, targets)
    results = {"experiment": "paper-torso", "robot": robot, "env": env_id,
               "env_kwargs": {k: {"servo_interpolation": SERVO_INTERPOLATION, **base, **v} for k, v in {
                   "full": {"torso": "full", "upper_body_motion": "gait"},
                   "emulator": {"torso": "emulator", "emulator_trajectory": "emulator_trajectory.npz"},
                   "rigid": {"torso": "rigid"}}.items()},
               "policy": "zmp-preview", "metrics": metrics, "lower_body": lower, "reproduction_table": table,
               "figures": figures}
    return _write(out, f"Reproduction: torso emulator (Mohamed, Gravez, Ouezdou), {robot}", body_md, results)


def _fmt(x: float) -> str:
    return f"{100 * x:.1f} %"


def _saturation_sentence(saturation: dict[str, dict[str, Any]], raised: float) -> str:
    """The report's account of the actuators at their force limits in each walk (:func:`walk`'s ``saturation``)."""
    tag = f"torque_scale {raised:g}"
    parts = []
    for name, v in saturation.items():
        if tag in name:
            continue
        top = sorted(v["actuators"].items(), key=lambda kv: -kv[1])[:2]
        parts.append(f"{name} {_fmt(v['at_limit_fraction'])}"
                     + (" (" + ", ".join(f"{a} {_fmt(f)}" for a, f in top) + ")" if top else ""))
    peak = max(v["peak_force_ratio"] for k, v in saturation.items() if tag in k)
    return ("At the robot's own limits an actuator is at its limit in this share of the physics steps: "
            + "; ".join(parts) + f". At {tag} none is (peak force / limit {peak:.2f}).")


def _report(env_id: str, m: dict, lower: dict, table: dict, couplings: dict, residual: dict,
            targets: dict) -> list[str]:
    window_ms = f"{m['impact_window_s'] * 1000:.0f}"
    lines = [
        f"Env `{env_id}`, policy `zmp-preview`, `servo_interpolation='{SERVO_INTERPOLATION}'` in every walk, the "
        "robot's own torque limits except in the rows and targets marked torque_scale "
        f"{m['unsaturated_torque_scale']:g}; full torso with `upper_body_motion='gait'`; CoM height "
        f"{m['com_height_m']:g} m in every walk. Upper body "
        f"{m['upper_body_mass_kg']:.3f} kg, its CoM {m['emulator_a_m'] * 1000:.1f} mm above the waist (the "
        "emulator's a). Paper axes: x walking, y vertical, z lateral.",
        "",
        "## Couplings (paper eqs. 1-2, fitted on the measured full-torso wrench)",
        "",
        "| coupling | slope | R² | paper sign | residual RMS / range |",
        "|---|---|---|---|---|",
        f"| Mx = k1 Fz | k1 = {couplings['k1']:.4f} m | {couplings['r2_k1']:.4f} | k1 > 0: "
        f"{'yes' if couplings['k1'] > 0 else 'no'} | {_fmt(residual['Mx'])} |",
        f"| Mz = k2 Fx | k2 = {couplings['k2']:.4f} m | {couplings['r2_k2']:.4f} | k2 < 0: "
        f"{'yes' if couplings['k2'] < 0 else 'no'} | {_fmt(residual['Mz'])} |",
        "",
        f"The wrench is the waist sensor at every {m['physics_step_s'] * 1000:.0f} ms physics step (the values each "
        f"step's forward pass computed). Every comparison leaves out the first {m['settle_s']:g} s, the reset's "
        "settling while the servos pick up the robot's weight from their unloaded start; the full torso's ranges "
        "without / with it: " + ", ".join(f"{c} {m['range'][c]:.3g} / {m['range_with_settling'][c]:.3g}"
                                         for c in PAPER_NAMES) + " (N, N m). The diagnostic forward pass at each control tick (the integrated state with "
        "the ctrl the step ended with, a pairing the simulation never computes) gives k1 = "
        f"{m['k1_tick_forward']:.4f} m (R² {m['r2_k1_tick_forward']:.3f}, residual "
        f"{_fmt(m['coupling_residual_tick_forward_Mx'])}), k2 = {m['k2_tick_forward']:.4f} m (R² "
        f"{m['r2_k2_tick_forward']:.3f}, residual {_fmt(m['coupling_residual_tick_forward_Mz'])}).",
        "",
        f"On the fixed-base wrench (the upper body embedded at O, the paper's setting): k1 = {m['k1_fixed_base']:.4f} m "
        f"(R² {m['r2_k1_fixed_base']:.3f}), k2 = {m['k2_fixed_base']:.4f} m (R² {m['r2_k2_fixed_base']:.3f}).",
        "",
        "## Emulator replay vs full torso (RMS error / full torso's range, per component)",
        "",
        "| | Fx | Fy | Fz | Mx | My | Mz |",
        "|---|---|---|---|---|---|---|",
        *(f"| {label} | " + " | ".join(_fmt(m[f"rel_rms_{key}{c}"]) for c in PAPER_NAMES) + " |" for label, key in (
            ("emulator (walk replay)", ""),
            ("rigid torso (walk)", "rigid_"),
            (f"emulator (walk), touch-downs ± {window_ms} ms left out", "impact_excluded_"),
            (f"rigid (walk), touch-downs ± {window_ms} ms left out", "rigid_impact_excluded_"),
            ("full torso, gait amplitudes x (1 + 5e-4) (walk)", "full_perturbed_"),
            (f"emulator (walk), torque limits x {m['unsaturated_torque_scale']:g} (legs unsaturated)", "unsaturated_"),
            (f"the same, touch-downs ± {window_ms} ms left out", "unsaturated_impact_excluded_"),
            ("emulator vs full, both by the diagnostic forward pass at the ticks", "tick_forward_"),
            ("emulator on the full walk's pelvis motion", "same_base_"),
            ("rigid on the full walk's pelvis motion", "same_base_rigid_"),
            ("emulator on the full walk's pelvis, instantaneous accelerations", "same_base_instant_"),
            ("rigid on the full walk's pelvis, instantaneous accelerations", "same_base_instant_rigid_"),
            ("RPPP fixed base vs target", "fixed_base_"))),
        "",
        "Rows 1-2: closed-loop walks (each torso's own walk; the walks drift apart, see the lower-body table); "
        "rows 3-4 the same without the samples within the window around any touch-down of either walk "
        f"({_fmt(m['impact_excluded_kept_fraction'])} of the samples kept); row 5: the full torso's walk again with "
        "its gait-motion amplitudes changed by 0.05 %, the closed loop's own sensitivity. Rows 6-7: the full and the "
        f"emulator walk again with every torque limit x {m['unsaturated_torque_scale']:g} (the emulator on the "
        "trajectory solved from that full walk), against that full walk; its coupling residuals are "
        f"Mx {_fmt(m['coupling_residual_unsaturated_Mx'])}, Mz {_fmt(m['coupling_residual_unsaturated_Mz'])}. "
        + _saturation_sentence(m["saturation"], m["unsaturated_torque_scale"]) + " Row 8: both walks' "
        "wrench from a forward pass at each control tick's state with the ctrl the step ended with instead of the "
        "sensor: the position servos follow their ramped targets with a lag, and a target stopped for one "
        "physics step h takes kp qd h off each servo's force, an error the walks carry differently: in the full walk "
        "the "
        "forward pass at the tick is off the next physics step's sensor value by " + ", ".join(
            f"{c} {_fmt(m[f'tick_forward_offset_{c}'])}" for c in PAPER_NAMES) + " (RMS / range), while successive "
        "physics steps' sensor values differ by at most " + _fmt(max(m[f"physics_step_jump_{c}"] for c in PAPER_NAMES))
        + ". "
        "Rows 9-10: both torsos moved kinematically along the full walk's recorded pelvis motion (inverse dynamics; "
        "the emulator on its solved joint trajectories), so only the mechanisms differ; the pelvis' velocities "
        "and accelerations are central differences at the control step, which smooth the touch-down impacts. "
        "Rows 11-12: the same with the full walk's state and acceleration at every physics step (impacts "
        "included; against the measured wrench; the full torso's own inverse dynamics there reproduces its sensor "
        f"to {m['inverse_dynamics_check']:.1e} of the largest range). Row 13: the emulator on a fixed base (the "
        "paper's setting) against the fixed-base target.",
        "",
        "Composite inertia about the waist at rest, emulator vs upper body (rigid option): largest entry "
        f"difference {_fmt(m['waist_inertia_max_rel_diff'])} of the largest entry (the emulator keeps the "
        "diagonal of the upper body's inertia about its CoM and drops its products).",
        "",
        "Inertia the upper body's joints release at O (a pelvis acceleration leaves it behind: the Schur "
        "complement of the joints' block of the mass matrix, `released_inertia`), about x, y, z (kg m²) / along "
        "x, y, z (kg): full torso " + " / ".join(f"{v:.4g}" for v in m["released_inertia_full"]) + ", emulator "
        + " / ".join(f"{v:.4g}" for v in m["released_inertia_emulator"]) + ", of the composite "
        + " / ".join(f"{v:.4g}" for v in m["composite_inertia"]) + ". The emulator's stator matches the yaw "
        "entry; the RPPP with the paper's mass ratios releases in pitch only its fore-aft slider's m3 a² and "
        "along x only m3.",
        "",
        "Emulator joint tracking in the walk (RMS of measured - solved): " + ", ".join(
            f"{j} {v:.2e}" for j, v in m["emulator_tracking_rms"].items()) + " (rad, m).",
        "",
        "Targets: " + ", ".join(f"{k}: {'met' if v else 'NOT met'}" for k, v in targets.items()) + ".",
        "",
        "Emulator joint periodicity (max |q(t+T) - q(t)| over the steady cycles / range): "
        + ", ".join(f"{j} {_fmt(v)}" for j, v in m["periodicity"].items()) + "; joint spans "
        + ", ".join(f"{j} {v:.4f}" for j, v in m["joint_span"].items()) + " (rad, m).",
        "",
        "## Lower body across the torso options",
        "",
        "| torso | steps | ZMP tracking RMS (mm) | ZMP diff vs full RMS (mm) | pelvis diff vs full RMS (mm) | "
        "touch-down shift vs full (ms, mean) | heading at the end (mrad) | heading diff vs full at the end (mrad) | "
        "physics steps with an actuator at its limit | peak force / limit |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, v in lower.items():
        lines.append(f"| {name} | {v['steps_completed']} | {v['zmp_rms_mm']:.2f} | {v['zmp_diff_rms_mm']:.3f} | "
                     f"{v['pelvis_diff_rms_mm']:.3f} | {v['touch_down_shift_ms']:.1f} | {v['heading_end_mrad']:.1f} | "
                     f"{v['heading_diff_end_mrad']:.1f} | "
                     f"{_fmt(v['at_limit_fraction'])} | {v['peak_force_ratio']:.3f} |")
    lines += ["", f"The rows marked torque_scale {m['unsaturated_torque_scale']:g} compare against the full walk at "
              "those limits."]
    lines += [
        "",
        "## Which components each mechanism reproduces (paper sections 4.1-4.3)",
        "",
        "Fixed-base target (the upper body embedded at O, animated with its recorded joints) over whole steady "
        "gait cycles, each mechanism's GSE solved for its inputs (periodic); RMS error / std of the component, "
        "means removed (about 0: reproduced, about 1 or more: not). RR and RPP with the paper's Tables 1-2 scaled "
        "to the upper body (masses x M/54 kg, lengths x a/0.35 m); the RPPP row is the emulator's first-integral "
        "solution (the trajectories replayed in the walk).",
        "",
        "| mechanism | inputs | " + " | ".join(PAPER_NAMES) + " |",
        "|---|---|" + "---|" * len(PAPER_NAMES),
    ]
    inputs = {"RR": "My, Mz", "RPP": "My, Fy, Fz", "RPPP": "My, Fx, Fy, Fz"}
    for mech, comps in table.items():
        cells = (["no periodic solution"] + [""] * (len(PAPER_NAMES) - 1) if comps is None else
                 [f"{comps[c]:.2f}{' ✓' if comps[c] < 0.3 else ''}" for c in PAPER_NAMES])
        lines.append(f"| {mech} | {inputs[mech]} | " + " | ".join(cells) + " |")
    lines += [""] + [f"{mech}: {why}." for mech, why in m["reproduction_unsolved"].items()]
    lines += [
        "",
        "✓: error below 0.3 of the component's std. The paper's My (vertical moment) sums both sliders' "
        "terms here: the paper prints a minus before the m5 term, a sign error (tests/test_torso.py checks the "
        "analytic wrench against MuJoCo's sensors).",
        "",
        "Figures: `wrench_forces.png` (Fig. 9), `wrench_moments.png` (Fig. 10), `emulator_joints.png` (Fig. 11), "
        "`couplings.png`, `lower_body.png`.",
    ]
    return lines


def _figures(out: Path, t_wrench: np.ndarray, full: np.ndarray, emu: np.ndarray, rigid: np.ndarray, sol: Any,
             wf: dict, we: dict, wr: dict, couplings: dict, n: int) -> list[str]:
    """The report's PNGs: the wrenches (paper axes, at every physics step, times ``t_wrench``), the emulator's
    joints, the couplings and the lower body (the first ``n`` control steps)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_envs.robots.torso import EMULATOR_JOINTS

    names = []
    for fname, cols, unit, title in (("wrench_forces.png", (0, 1, 2), "N", "forces (paper Fig. 9)"),
                                     ("wrench_moments.png", (3, 4, 5), "N m", "moments (paper Fig. 10)")):
        fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
        for ax, c in zip(axes, cols):
            ax.plot(t_wrench, full[:, c], "k", lw=1.0, label=f"{PAPER_NAMES[c]} full torso")
            ax.plot(t_wrench, emu[:, c], "C3--", lw=0.9, label=f"{PAPER_NAMES[c]} emulator")
            ax.plot(t_wrench, rigid[:, c], "C0:", lw=0.8, label=f"{PAPER_NAMES[c]} rigid")
            ax.set_ylabel(f"{PAPER_NAMES[c]} ({unit})")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=3, loc="upper right")
        axes[0].set_title(f"Waist wrench on the upper body, {title}; paper axes")
        axes[-1].set_xlabel("t (s)")
        save_figure(fig, out / fname, names, dpi=100)

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for j, name in enumerate(EMULATOR_JOINTS):
        ax, scale, unit = (axes[0], 1.0, "rad") if j == 0 else (axes[1], 1000.0, "mm")
        ax.plot(wf["t"][:n], scale * sol.q[:n, j], lw=1, label=f"{name} ({unit}, solved)")
        ax.plot(we["t"][:n], scale * we["q_emulator"][:n, j], "k:", lw=0.6)
    axes[0].set_ylabel("yaw q1 (rad)")
    axes[1].set_ylabel("sliders q2..q4 (mm)")
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("Emulator joint motions (paper Fig. 11); dotted: measured in the replay")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save_figure(fig, out / "emulator_joints.png", names, dpi=100)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (xi, yi, k, r2, lab) in zip(axes, ((2, 3, couplings["k1"], couplings["r2_k1"], "k1"),
                                               (0, 5, couplings["k2"], couplings["r2_k2"], "k2"))):
        ax.plot(full[:, xi], full[:, yi], ".", ms=1.5)
        xs = np.linspace(full[:, xi].min(), full[:, xi].max(), 2)
        b = float(np.mean(full[:, yi] - k * full[:, xi]))
        ax.plot(xs, k * xs + b, "r", lw=1, label=f"{lab} = {k:.4f} m, R² = {r2:.3f}")
        ax.set_xlabel(f"{PAPER_NAMES[xi]} (N)")
        ax.set_ylabel(f"{PAPER_NAMES[yi]} (N m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Couplings Mx = k1 Fz, Mz = k2 Fx (paper eqs. 1-2), full torso")
    save_figure(fig, out / "couplings.png", names, dpi=100)

    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for ax, (key, i, lab) in zip(axes, (("zmp", 1, "ZMP y (mm)"), ("zmp", 0, "ZMP x (mm)"),
                                        ("pelvis", 1, "pelvis y (mm)"))):
        if key == "zmp":
            ax.plot(wf["t"][:n], 1000 * wf["zmp_ref"][:n, i], "k--", lw=0.8, label="reference")
        for w, style, name in ((wf, "k", "full"), (we, "C3", "emulator"), (wr, "C0", "rigid")):
            ax.plot(w["t"][:n], 1000 * w[key][:n, i], style, lw=0.8, label=name)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title("Lower body across the torso options")
    save_figure(fig, out / "lower_body.png", names, dpi=100)
    return names


__all__ = ["ROBOTS", "paper_torso", "scaled_mechanisms", "walk"]
