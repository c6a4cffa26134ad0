"""The walking task's torso options: which upper body the robot carries and who drives its joints.

Kwargs of ``biped_envs/HOAP3Walk-v0`` and ``biped_envs/TEOWalk-v0`` (validated here, :func:`torso_options`):

* ``torso``: ``"full"`` (the articulated upper body), ``"rigid"`` (lumped into one body with the same mass, CoM
  and inertia about the waist) or ``"emulator"`` (the RPPP torso emulator of B. Mohamed, F. Gravez,
  F. B. Ouezdou, "Emulation of the Human Torso Dynamic Effects During Walking Gait", IEEE RO-MAN workshop,
  Fig. 8 and Table 3, scaled to the robot): :mod:`biped_envs.robots.torso`.
* ``upper_body_motion`` (``torso="full"`` only): ``"policy"`` (default: the upper-body servos are actions; the
  nominal action holds the stance by PD) or ``"gait"`` (the task drives them along a gait-synchronized motion,
  :func:`gait_swing`, and they leave the action space).  Amplitudes ``arm_swing_deg`` (shoulder pitch, each
  arm in anti-phase with its leg), ``trunk_yaw_deg`` (trunk counter-rotation, with the forward arm) and
  ``trunk_pitch_deg`` (a forward lean at twice the step frequency), each only where the robot has the joint.
* ``emulator_control`` (``torso="emulator"`` only): ``"trajectory"`` (default: the four emulator joints follow
  ``emulator_trajectory`` through their servos, not actions) or ``"policy"`` (the four joints are appended to
  the action space and their positions and velocities to the observation, blocks ``emulator_q`` and
  ``emulator_qd``).
* ``emulator_trajectory`` (trajectory control only): a mapping or an ``.npz`` file with ``t`` (s, increasing),
  ``q`` ``(n, 4)`` (rad, m: yaw, fore-aft, vertical, lateral) and optionally ``qd``, ``qdd`` and ``period``
  (s: the motion repeats with it); without it the emulator holds q = 0 (a rigid body with the upper body's
  mass and CoM).  The servo command is the computed-torque inverse of the critically damped servo
  ``m qdd + g = kp (u - q) - kv qd`` (``g``: the joint's gravity load): ``u = q + (kv / kp) qd + (m qdd + g) / kp``,
  so a free joint tracks the trajectory without the servo lag or the vertical slider's sag; ``u`` is given at
  the control ticks and ramps linearly between them (the servo's target integrates its ctrl,
  :func:`biped_envs.robots.torso.emulator_torso`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from os import PathLike
from typing import Any, Mapping

import mujoco
import numpy as np

from ..robots import torso as torso_variants
from ..robots.servo import ServoMap
from ..validation import check_choice, check_real

UPPER_BODY_MOTIONS: tuple[str, ...] = ("policy", "gait")
SWING_KINDS: tuple[str, ...] = ("arm_swing", "trunk_yaw", "trunk_pitch")
TORSO_KWARGS: frozenset[str] = frozenset({"torso", "emulator_control", "upper_body_motion", "emulator_trajectory"}
                                         | {f"{k}_deg" for k in SWING_KINDS})


@dataclass(frozen=True)
class TorsoOptions:
    """The validated torso kwargs (module docstring)."""

    torso: str
    emulator_control: str | None
    upper_body_motion: str
    amplitudes_deg: Mapping[str, float]
    trajectory: Mapping[str, np.ndarray] | None


def torso_options(env_id: str, kwargs: dict[str, Any], joints: Mapping[str, tuple[tuple[str, float], ...]],
                  default_deg: Mapping[str, float]) -> TorsoOptions:
    """Pop and validate the torso kwargs of ``kwargs``.

    ``joints``: swing kind -> ((joint, sign), ...) of the robot (kinds it lacks are absent); ``default_deg``:
    the amplitudes of ``upper_body_motion="gait"`` when not given.

    Raises:
        ValueError: an unknown ``torso`` / ``emulator_control`` / ``upper_body_motion`` (naming the allowed
            values); ``emulator_control`` or ``emulator_trajectory`` without ``torso="emulator"``;
            ``upper_body_motion="gait"`` without ``torso="full"``; an amplitude without it or for a joint the
            robot lacks; a malformed trajectory.
    """
    torso = kwargs.pop("torso", "full")
    control = torso_variants.check_torso_options(torso, kwargs.pop("emulator_control", None))
    motion = check_choice("upper_body_motion", kwargs.pop("upper_body_motion", "policy"), UPPER_BODY_MOTIONS)
    if motion == "gait" and torso != "full":
        raise ValueError(f"{env_id}: upper_body_motion='gait' needs torso='full' (got torso={torso!r}); "
                         f"the {torso} torso has no upper-body joints")
    amplitudes: dict[str, float] = {}
    for kind in SWING_KINDS:
        key = f"{kind}_deg"
        if key not in kwargs:
            continue
        value = check_real(key, kwargs.pop(key), low=0.0, high=45.0)
        if motion != "gait":
            raise ValueError(f"{env_id}: {key}={value!r} needs upper_body_motion='gait' (got {motion!r})")
        if kind not in joints and value != 0.0:
            raise ValueError(f"{env_id}: {key}={value!r}, but this robot has no joint for it; "
                             f"allowed amplitudes: {', '.join(f'{k}_deg' for k in joints)}")
        amplitudes[kind] = value
    if motion == "gait":
        amplitudes = {k: amplitudes.get(k, default_deg.get(k, 0.0)) for k in joints}
    trajectory = kwargs.pop("emulator_trajectory", None)
    if trajectory is not None:
        if control != "trajectory":
            raise ValueError(f"{env_id}: emulator_trajectory needs torso='emulator' with emulator_control="
                             f"'trajectory' (got torso={torso!r}, emulator_control={control!r})")
        trajectory = load_trajectory(trajectory)
    return TorsoOptions(torso, control, motion, amplitudes, trajectory)


def load_trajectory(source: Mapping[str, Any] | str | PathLike) -> dict[str, np.ndarray]:
    """An emulator trajectory (module docstring) from a mapping or an ``.npz`` file, checked."""
    if isinstance(source, (str, PathLike)):
        with np.load(source) as data:
            source = {k: data[k] for k in data.files}
    if not isinstance(source, Mapping) or "t" not in source or "q" not in source:
        raise ValueError("emulator_trajectory must be a mapping or .npz with keys 't' (s) and 'q' (n, 4); "
                         f"got {type(source).__name__}")
    t = np.asarray(source["t"], dtype=float).reshape(-1)
    n = len(torso_variants.EMULATOR_JOINTS)
    out = {"t": t}
    for key in ("q", "qd", "qdd"):
        if key in source:
            arr = np.asarray(source[key], dtype=float)
            if arr.shape != (t.size, n) or not np.isfinite(arr).all():
                raise ValueError(f"emulator_trajectory[{key!r}] must be finite with shape ({t.size}, {n}); "
                                 f"got {arr.shape}")
            out[key] = arr
    if t.size < 2 or not np.all(np.diff(t) > 0.0):
        raise ValueError("emulator_trajectory['t'] must hold at least 2 increasing times")
    if "period" in source:
        out["period"] = np.array(check_real("emulator_trajectory['period']", float(source["period"]), low=0.0,
                                            low_open=True))
    return out


def gait_swing(feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
    """The gait phase signal ``d`` (n,) in [-1, 1]: the left sole's lead over the right one along the walking
    heading, over its largest value in the pattern.  +1 when the left foot is a full step ahead, 0 with the
    feet side by side (start and end), so arm swing and trunk rotation start and stop with the walk."""
    heading = feet_yaw.mean(axis=1)
    lead = np.cos(heading) * (feet[:, 1, 0] - feet[:, 0, 0]) + np.sin(heading) * (feet[:, 1, 1] - feet[:, 0, 1])
    peak = float(np.abs(lead).max())
    return lead / peak if peak > 1e-9 else np.zeros_like(lead)


def swing_targets(d: np.ndarray, amplitudes_deg: Mapping[str, float],
                  joints: Mapping[str, tuple[tuple[str, float], ...]]) -> dict[str, np.ndarray]:
    """Joint offsets (rad, (n,) each) of the gait-synchronized upper-body motion from the phase signal ``d``:
    arm swing ``sign A d`` (the arm opposite to the leading leg swings forward), trunk yaw ``sign A d`` (the
    shoulders turn with the forward arm), trunk pitch ``sign A d^2`` (twice the step frequency)."""
    out: dict[str, np.ndarray] = {}
    for kind, pairs in joints.items():
        amp = math.radians(amplitudes_deg.get(kind, 0.0))
        shape = d * d if kind == "trunk_pitch" else d
        for joint, sign in pairs:
            out[joint] = out.get(joint, 0.0) + sign * amp * shape
    return out


def sample_trajectory(traj: Mapping[str, np.ndarray], times: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                                    np.ndarray]:
    """(q, qd, qdd) ``(len(times), 4)`` of an emulator trajectory at ``times`` (linear interpolation; with a
    ``period`` the times wrap, else they clamp to the ends).  Missing ``qd`` / ``qdd`` are central differences
    of ``q`` (periodic wrap with a ``period``)."""
    t = traj["t"]
    period = float(traj["period"]) if "period" in traj else None
    tt = (times - t[0]) % period + t[0] if period is not None else np.clip(times, t[0], t[-1])
    q = traj["q"]

    def derivative(x: np.ndarray) -> np.ndarray:
        if period is not None:
            step = period / x.shape[0]
            return (np.roll(x, -1, axis=0) - np.roll(x, 1, axis=0)) / (2.0 * step)
        return np.gradient(x, t, axis=0)

    qd = traj["qd"] if "qd" in traj else derivative(q)
    qdd = traj["qdd"] if "qdd" in traj else derivative(qd)
    if period is not None:  # interpolate on the closed loop
        tp = np.concatenate([t, [t[0] + period]])
        wrap = lambda x: np.concatenate([x, x[:1]])  # noqa: E731
        q, qd, qdd = wrap(q), wrap(qd), wrap(qdd)
    else:
        tp = t
    interp = lambda x: np.stack([np.interp(tt, tp, x[:, j]) for j in range(x.shape[1])], axis=1)  # noqa: E731
    return interp(q), interp(qd), interp(qdd)


def emulator_servo_command(model: mujoco.MjModel, qpos: np.ndarray, q: np.ndarray, qd: np.ndarray,
                           qdd: np.ndarray) -> np.ndarray:
    """``(n, 4)`` trajectory-servo ctrl ``u = q + (kv / kp) qd + (m qdd + g) / kp`` (module docstring) with ``kp``,
    ``kv`` of each ``<joint>_trajectory`` actuator, ``m`` the joint-space inertia diagonal of its joint at
    ``qpos`` (the slider's mass; for the yaw, the whole platform's inertia about the axis) and ``g`` its
    gravity load there (``qfrc_bias`` at rest: ``m4 g`` on the vertical slider, zero on the others with the
    pelvis upright), so the vertical slider does not sag by ``g / w^2`` below its trajectory."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    u = np.empty_like(q)
    for i, joint in enumerate(torso_variants.EMULATOR_JOINTS):
        act = model.actuator(torso_variants.trajectory_actuator(joint))
        kp, kv = float(act.gainprm[0]), -float(act.biasprm[2])
        dof = int(model.jnt_dofadr[model.joint(joint).id])
        lo, hi = act.actrange
        gravity = float(data.qfrc_bias[dof])  # at rest: the joint's gravity load (the vertical slider's m4 g)
        u[:, i] = np.clip(q[:, i] + kv / kp * qd[:, i] + (full[dof, dof] * qdd[:, i] + gravity) / kp, lo, hi)
    return u


@dataclass(frozen=True)
class TorsoDrive:
    """The split of the model's actuators between the action and the task.

    Attributes:
        action_actuators: model actuator indices driven by the action, in action order.
        ctrl_table: ``(n_ticks, nu)`` ctrl of the task-driven actuators for the control step starting at each
            pattern tick (their columns; the action columns hold the start stance), or None when every
            actuator is an action (the ctrl is the action).
    """

    action_actuators: np.ndarray
    ctrl_table: np.ndarray | None


def torso_drive(model: mujoco.MjModel, options: TorsoOptions, nominal_ctrl: np.ndarray, start_qpos: np.ndarray,
                pattern: Mapping[str, np.ndarray], dt: float,
                joints: Mapping[str, tuple[tuple[str, float], ...]]) -> TorsoDrive:
    """Which actuators the action drives and the task's ctrl table for the others (module docstring).

    Prescribed joints: the upper body's servos with ``upper_body_motion="gait"`` (targets: the start stance plus
    :func:`swing_targets` of :func:`gait_swing`, at each tick) and the emulator's trajectory servos (their
    ctrl is the target's rate: the target, their activation, ramps over each control step from the
    :func:`emulator_servo_command` of the trajectory at its start to that at its end; q = 0 without one).
    """
    nu = model.nu
    names = [model.actuator(i).name for i in range(nu)]
    prescribed = np.zeros(nu, dtype=bool)
    n_ticks = pattern["t"].size
    table = np.tile(nominal_ctrl, (n_ticks, 1))
    if options.upper_body_motion == "gait":
        servo = ServoMap.of(model)
        offsets = swing_targets(gait_swing(pattern["feet_pos"], pattern["feet_yaw"]), options.amplitudes_deg,
                                joints)
        upper = [i for i, n in enumerate(names) if n in {j for pairs in joints.values() for j, _ in pairs}]
        for i in upper:
            joint = servo.joints[i]
            q0 = start_qpos[model.jnt_qposadr[model.joint(joint).id]]
            target = np.clip(q0 + offsets[joint], servo.lower[i], servo.upper[i])
            table[:, i] = (target - servo.mid[i]) / servo.half[i]
            prescribed[i] = True
    if options.emulator_control == "trajectory":
        cols = [names.index(torso_variants.trajectory_actuator(j)) for j in torso_variants.EMULATOR_JOINTS]
        if options.trajectory is None:
            table[:, cols] = 0.0
        else:  # the target ramps from the command at each tick to the next one's (target 0 at reset)
            times = np.arange(1, n_ticks + 1) * dt
            q, qd, qdd = sample_trajectory(options.trajectory, times)
            u = emulator_servo_command(model, start_qpos, q, qd, qdd)
            table[:, cols] = np.diff(np.vstack([np.zeros((1, len(cols))), u]), axis=0) / dt
        prescribed[cols] = True
    action = np.flatnonzero(~prescribed)
    return TorsoDrive(action, table if prescribed.any() else None)
