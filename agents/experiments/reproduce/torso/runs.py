"""The walks of the experiment: one ``zmp-preview`` episode recorded at every physics step (:func:`walk`), the three
torsos' walks of one condition (:func:`torso_walks`) and all the walks the comparison needs (:func:`comparison_walks`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ....controllers.zmp_preview import without_push_recovery
from ....registry import make_policy
from .emulator import EmulatorDesign, solve_emulator

ROBOTS: dict[str, str] = {"hoap3": "biped_envs/HOAP3Walk-v0", "teo": "biped_envs/TEOWalk-v0"}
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
#: a servo counts as at its limit from this fraction of its force range on
SATURATION_FRACTION = 1.0 - 1e-9
#: relative change of the full torso's gait-motion amplitudes in the closed-loop sensitivity walk
PERTURBATION = 5e-4


def walk_kwargs(robot: str, com_height: float | None = None) -> dict[str, Any]:
    """The env kwargs every walk of ``robot``'s experiment adds to its walking env's defaults.

    HOAP-3 walks at the height of the package's thesis walk (``biped reproduce thesis-hoap3-walk``,
    :func:`agents.experiments.reproduce.walk.walking_height`: the highest CoM height on a 2.5 mm grid whose pattern
    keeps both knees bent >= 20 deg, 0.28 m), where no actuator of any torso's walk reaches its torque limit.
    HOAP3Walk's default 0.27 m (kept for the shipped walking agent) bends the knees more: the full torso's walk
    holds them at their 4.5 N m peak torque (manual Table 6.5-1) in about a seventh of its physics steps, and the
    clipping differs between the torsos.  TEO walks at its env's default.  ``com_height`` (m) replaces either choice.
    """
    from biped_envs.validation import check_choice, check_positive

    check_choice("robot", robot, tuple(ROBOTS))
    if com_height is not None:
        check_positive("com_height", com_height)
        return {"com_height": float(com_height)}
    if robot == "hoap3":
        from ..walk import walking_height
        return {"com_height": walking_height()[0]}
    return {}


def physics_steps(model: Any, data: Any, before: np.ndarray, after: np.ndarray, frame_skip: int,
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


def tick_forward_wrench(model: Any, data: Any, row: np.ndarray) -> np.ndarray:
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

    Per physics step (:func:`physics_steps`; M = N x frame_skip samples): ``wrench`` (M, 6; pelvis frame,
    package axes), ``t_wrench`` (M,: the time of the state each sample was computed at), ``qpos_phys``,
    ``qvel_phys``, ``qacc_phys``; ``saturation``: the share of physics steps with an actuator at its force limit
    (:data:`SATURATION_FRACTION`), the peak |force| / limit and each saturating actuator's share.  Per control
    step (N): ``t``, ``qpos`` and the pelvis position at the tick,
    ``zmp`` and ``zmp_ref``, the feet's normal forces (the env's read-outs), the emulator's joint positions if it
    has them, and ``wrench_tick_forward`` (:func:`tick_forward_wrench`).  ``touch_downs``: the times a foot's
    normal force rises from zero (touch-downs and contact bounces)."""
    import gymnasium as gym
    import mujoco

    from biped_envs.robots.torso import EMULATOR_JOINTS

    env = gym.make(env_id, reset_noise_deg=0.0, **{"servo_interpolation": SERVO_INTERPOLATION, **env_kwargs})
    task = env.unwrapped.task
    sim = env.unwrapped.core.sim
    model = task.model
    data = mujoco.MjData(model)
    policy = make_policy("zmp-preview", env, **without_push_recovery(env_id))     # the paper's controller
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
        steps.append(physics_steps(model, replay, before, sim.rows[0], sim.frame_skip, ramp_from,
                                   task.ramped_actuators))
        rec["wrench_tick_forward"].append(tick_forward_wrench(model, data, sim.rows[0]))  # data: that state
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


def check_walk(name: str, env_id: str, w: dict[str, Any]) -> None:
    """Raise RuntimeError unless the walk ``w`` (of ``env_id`` with the torso ``name``) completed its plan."""
    if w["fell"] or w["steps_completed"] < w["plan_steps"]:
        raise RuntimeError(f"{env_id} with {name} did not complete its walk (fell={w['fell']}, steps "
                           f"{w['steps_completed']} of {w['plan_steps']}, t={w['t'][-1]:.2f} s): the torso analysis "
                           "needs a complete zmp-preview walk of this robot")


def torso_walks(env_id: str, body: Any, params: Any, label: str = "",
                **env_kwargs: Any) -> tuple[dict, Any, np.ndarray, dict, dict]:
    """The three torsos' walks of one condition (``env_kwargs`` on top of each walk's): the full torso with its
    gait motion, the emulator on the trajectory solved from that walk (:func:`solve_emulator`) and the rigid
    torso; each must complete its plan (``label`` names the condition in the error).

    Returns:
        ``(full walk, solution, fixed-base target wrench, emulator walk, rigid walk)``.
    """
    full = walk(env_id, {"torso": "full", "upper_body_motion": "gait", **env_kwargs})
    check_walk(f"torso='full'{label}", env_id, full)
    sol, target = solve_emulator(full, body, params)
    emu = walk(env_id, {"torso": "emulator", **env_kwargs,
                        "emulator_trajectory": {"t": full["t"], "q": sol.q, "qd": sol.qd, "qdd": sol.qdd}})
    check_walk(f"torso='emulator'{label}", env_id, emu)
    rigid = walk(env_id, {"torso": "rigid", **env_kwargs})
    check_walk(f"torso='rigid'{label}", env_id, rigid)
    return full, sol, target, emu, rigid


@dataclass
class Walks:
    """Every walk of the experiment (:func:`walk` records): the three torsos at the robot's own torque limits
    (the emulator on ``solution``, solved from ``full`` with its fixed-base ``target`` wrench), the full torso
    with its gait-motion amplitudes x (1 + :data:`PERTURBATION`), and the three torsos again with every torque
    limit x :data:`UNSATURATED_TORQUE_SCALE`."""

    full: dict[str, Any]
    solution: Any
    target: np.ndarray
    emulator: dict[str, Any]
    rigid: dict[str, Any]
    perturbed: dict[str, Any]
    unsaturated_full: dict[str, Any]
    unsaturated_emulator: dict[str, Any]
    unsaturated_rigid: dict[str, Any]


def comparison_walks(env_id: str, design: EmulatorDesign, base: dict[str, Any],
                     say: Callable[[str], None] = lambda text: None) -> Walks:
    """The :class:`Walks` of ``env_id`` on the env kwargs ``base`` (:func:`walk_kwargs`) with the emulator of
    ``design``; ``say`` reports progress."""
    say(f"[paper-torso] {env_id}: walk with torso='full' and the gait motion of the upper body; the fixed-base "
        "target and the emulator's trajectories; replay with torso='emulator' on them, and torso='rigid'")
    full, sol, target, emu, rigid = torso_walks(env_id, design.body, design.params, **base)
    # the closed loop's own sensitivity: the full torso again, its gait-motion amplitudes changed by 0.05 %
    say("[paper-torso] sensitivity: torso='full' with the gait-motion amplitudes x (1 + 5e-4)")
    amplitudes = {f"{k}_deg": v * (1.0 + PERTURBATION) for k, v in full["task"].torso_options.amplitudes_deg.items()}
    perturbed = walk(env_id, {"torso": "full", "upper_body_motion": "gait", **base, **amplitudes})
    check_walk("torso='full' (perturbed)", env_id, perturbed)
    say(f"[paper-torso] torque limits x {UNSATURATED_TORQUE_SCALE:g} (legs unsaturated): torso='full', the "
        "emulator, torso='rigid'")
    unsat_full, _, _, unsat_emu, unsat_rigid = torso_walks(
        env_id, design.body, design.params, " (raised torque limits)",
        **{**base, "torque_scale": UNSATURATED_TORQUE_SCALE})
    return Walks(full, sol, target, emu, rigid, perturbed, unsat_full, unsat_emu, unsat_rigid)
