"""Torso variants (biped_envs.robots.torso) and the torso-wrench analysis (biped_envs.torso_wrench).

Reference: B. Mohamed, F. Gravez, F. B. Ouezdou, "Emulation of the Human Torso Dynamic Effects During Walking Gait"
(IEEE RO-MAN workshop): the RPPP reduced dynamics at O (Fig. 8, Table 3), RR (Table 1), RPP (Table 2).  The
second methods here are MuJoCo itself (inverse dynamics and its force/torque sensors), closed forms of single
harmonic motions, and trajectories known by construction.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import gymnasium as gym
import pytest

from biped_envs.robots import torso as T
from biped_envs.robots.hoap3 import (
    HOAP3_ARM_JOINTS,
    HOAP3_ASSET,
    HOAP3_HEAD_JOINTS,
    HOAP3_JOINTS,
    HOAP3_TRUNK_JOINTS,
    build_hoap3_model,
)
from biped_envs.robots.actuation import spec_to_radians
from biped_envs.robots.teo import TEO_ASSET
from biped_envs.torso_wrench import (
    COMPONENTS,
    GRAVITY,
    PAPER_COMPONENT,
    RPPParams,
    RPPPParams,
    RRParams,
    fit_couplings,
    package_to_paper,
    paper_to_package,
    reproduction_errors,
    reproduction_table,
    rppp_accelerations,
    rppp_wrench,
    rr_wrench,
    solve_inverse,
)


def _wrench(data: mujoco.MjData) -> np.ndarray:
    return np.concatenate([data.sensor(T.FORCE_SENSOR).data, data.sensor(T.TORQUE_SENSOR).data])


def _composite(model: mujoco.MjModel, data: mujoco.MjData, root: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CoM and inertia about the root body's frame origin of the root's subtree, world axes (test oracle)."""
    rid = model.body(root).id
    origin = data.xpos[rid]
    bodies = [b for b in range(model.nbody) if rid in _ancestors(model, b)]
    mass = sum(model.body_mass[b] for b in bodies)
    com = sum(model.body_mass[b] * (data.xipos[b] - origin) for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        r = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - origin
        inertia += r @ np.diag(model.body_inertia[b]) @ r.T + model.body_mass[b] * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _ancestors(model: mujoco.MjModel, b: int) -> list[int]:
    out = [b]
    while b > 0:
        b = model.body_parentid[b]
        out.append(b)
    return out


@pytest.fixture(scope="module")
def full() -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = build_hoap3_model("full")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return model, data


def test_rigid_lumps_the_upper_body(full):
    fm, fd = full
    mass, com, inertia = _composite(fm, fd, "chest")
    assert mass == pytest.approx(fm.body_subtreemass[fm.body("chest").id], rel=1e-12)
    np.testing.assert_allclose(com + fd.xpos[fm.body("chest").id], fd.subtree_com[fm.body("chest").id], atol=1e-12)
    rigid = build_hoap3_model("rigid")
    rd = mujoco.MjData(rigid)
    mujoco.mj_resetDataKeyframe(rigid, rd, rigid.key("home").id)
    mujoco.mj_forward(rigid, rd)
    cid = rigid.body("chest").id
    # ONE rigid body: no body below the chest, no upper-body joints left, no upper-body actuators
    assert not any(rigid.body_parentid[b] == cid for b in range(rigid.nbody))
    assert rigid.body_jntnum[cid] == 0
    upper = HOAP3_ARM_JOINTS + HOAP3_TRUNK_JOINTS + HOAP3_HEAD_JOINTS
    assert all(mujoco.mj_name2id(rigid, mujoco.mjtObj.mjOBJ_JOINT, j) < 0 for j in upper)
    assert rigid.nu == 12
    # same mass, CoM and inertia about the waist point as the full model's subtree in the nominal pose
    assert rigid.body_mass[cid] == pytest.approx(mass, rel=1e-12)
    rot = rd.ximat[cid].reshape(3, 3)
    d = rd.xipos[cid] - rd.xpos[cid]
    np.testing.assert_allclose(d, com, atol=1e-12)
    i_o = rot @ np.diag(rigid.body_inertia[cid]) @ rot.T + mass * (d @ d * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(i_o, inertia, atol=1e-12)
    assert rigid.body_subtreemass[0] == pytest.approx(fm.body_subtreemass[0], rel=1e-12)
    # the arms' and head's geoms ride along at their nominal places; the IMU is still on the chest
    np.testing.assert_allclose(rd.geom("head_collision").xpos, fd.geom("head_collision").xpos, atol=1e-12)
    np.testing.assert_allclose(rd.site("imu").xpos, fd.site("imu").xpos, atol=1e-12)
    assert rigid.body(rigid.site("imu").bodyid[0]).name == "chest"
    assert rigid.sensor("imu_acc").objid[0] == rigid.site("imu").id


@pytest.mark.parametrize("torso", ["full", "rigid", "emulator"])
def test_static_wrench_at_the_waist(torso, full):
    """At rest (inverse dynamics, zero acceleration) every variant's sensor reads the upper body's weight
    ``+M g z`` and its moment ``c x M g z`` about the waist: the pelvis holds the upper body up."""
    fm, fd = full
    mass, com, _ = _composite(fm, fd, "chest")
    model = build_hoap3_model(torso)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    data.qvel[:] = 0.0
    data.qacc[:] = 0.0
    mujoco.mj_inverse(model, data)
    weight = np.array([0.0, 0.0, mass * GRAVITY])
    np.testing.assert_allclose(_wrench(data), np.concatenate([weight, np.cross(com, weight)]), atol=1e-9)
    assert model.site(T.WRENCH_SITE).bodyid[0] == model.body("chest").id
    np.testing.assert_allclose(T.waist_wrench(model, data), _wrench(data), atol=1e-12)  # pelvis-aligned at home
    model.sensor("upper_body_floor_contact")  # the fall sensor on the chest subtree survives


def test_waist_wrench_in_the_pelvis_frame(full):
    """Full model with the waist pitched 0.4 rad: the site turns with the chest, :func:`waist_wrench` rotates
    its reading back into the pelvis frame: the weight is vertical there and the moment is c' x M g z with the
    pitched CoM c'."""
    fm = build_hoap3_model("full")
    data = mujoco.MjData(fm)
    mujoco.mj_resetDataKeyframe(fm, data, fm.key("home").id)
    data.qpos[fm.jnt_qposadr[fm.joint("waist_pitch").id]] = 0.4
    data.qvel[:], data.qacc[:] = 0.0, 0.0
    mujoco.mj_inverse(fm, data)
    mass, com, _ = _composite(fm, data, "chest")
    weight = np.array([0.0, 0.0, mass * GRAVITY])
    np.testing.assert_allclose(T.waist_wrench(fm, data), np.concatenate([weight, np.cross(com, weight)]), atol=1e-9)
    assert abs(_wrench(data)[0]) > 0.3 * weight[2]  # the raw site-frame reading is tilted


def test_emulator_sizing_and_actuators(full):
    fm, fd = full
    mass, com, _ = _composite(fm, fd, "chest")
    model = build_hoap3_model("emulator")
    names = [model.body(b).name for b in range(model.nbody)]
    emulator = [b for b in range(model.nbody) if model.body("chest").id in _ancestors(model, b)]
    assert sum(model.body_mass[b] for b in emulator) == pytest.approx(mass, rel=1e-12)  # exactly the upper body's
    m = {j: model.body_mass[model.body(f"{j}_slider").id] for j in T.EMULATOR_JOINTS[1:]}
    # the platform link m1 + m2: the turning platform plus the stator on the (welded) waist body
    platform = model.body_mass[model.body("torso_platform").id] + model.body_mass[model.body("chest").id]
    np.testing.assert_allclose(np.array([platform, *m.values()]) / mass, np.array([35, 7, 5, 7]) / 54, rtol=1e-12)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_kinematics(model, data)
    # yaw axis: vertical, over the upper body's CoM, at the CoM height a
    jid = model.joint("torso_yaw").id
    np.testing.assert_allclose(data.xanchor[jid] - data.xpos[model.body("chest").id], com, atol=1e-12)
    np.testing.assert_allclose(data.xaxis[jid], [0, 0, 1], atol=1e-12)
    for joint, axis in zip(T.EMULATOR_JOINTS[1:], ([1, 0, 0], [0, 0, 1], [0, 1, 0])):
        assert model.jnt_type[model.joint(joint).id] == mujoco.mjtJoint.mjJNT_SLIDE
        np.testing.assert_allclose(data.xaxis[model.joint(joint).id], axis, atol=1e-12)
    # default inertia: at q = 0 the emulator has the upper body's inertia about O (its diagonal about the CoM)
    ub = T.upper_body_inertia(fm, fd, "chest")
    emu = T.upper_body_inertia(model, data, "chest")
    shift = mass * (com @ com * np.eye(3) - np.outer(com, com))
    np.testing.assert_allclose(emu.inertia, np.diag(np.diag(ub.inertia_about_com())) + shift, atol=1e-12)
    assert abs(ub.inertia_about_com()[0, 2]) < 0.02 * ub.inertia_about_com()[0, 0]  # the dropped product is small
    # inertia="paper": the yaw inertia scaled from the paper's 3 kg m^2 by M a^2
    spec = mujoco.MjSpec.from_file(str(HOAP3_ASSET))
    spec_to_radians(spec)
    a = T.emulator_torso(spec, "chest", inertia="paper", stator=0.0).params.a
    paper = spec.compile()
    izz = sum(paper.body_inertia[paper.body(n).id][2] for n in names if n.startswith("torso_"))
    assert izz == pytest.approx(3.0 * mass * a * a / (54 * 0.35**2), rel=1e-12)
    # trajectory control (default): servos in group 3 whose target (activation) integrates ctrl, within the joint
    # range; legs stay the 12 policy actuators
    traj = [model.actuator(T.trajectory_actuator(j)) for j in T.EMULATOR_JOINTS]
    assert all(int(act.group[0]) == T.TRAJECTORY_ACTUATOR_GROUP for act in traj)
    assert [model.actuator(i).name for i in range(model.nu) if model.actuator_group[i] == 0] == list(HOAP3_JOINTS[:12])
    np.testing.assert_allclose(model.actuator_actrange[traj[1].id], model.jnt_range[model.joint("torso_fore_aft").id])
    assert all(int(act.dyntype[0]) == mujoco.mjtDyn.mjDYN_INTEGRATOR for act in traj)
    policy = build_hoap3_model("emulator", emulator_control="policy")
    assert [policy.actuator(i).name for i in range(12, 16)] == list(T.EMULATOR_JOINTS)
    np.testing.assert_allclose(policy.actuator_ctrlrange[12:], [[-1, 1]] * 4)
    assert build_hoap3_model("emulator", "torque", emulator_control="policy").actuator_biastype[12] == 0


def test_released_yaw_inertia_closed_form():
    """A body of mass m and inertia I_c about its CoM, on a vertical hinge at O with armature J, its CoM r off
    the axis: a yaw acceleration of the base leaves the hinge's coupling h = I_c + m r^2 over its joint-space
    inertia I_c + m r^2 + J behind, so the released inertia is h^2 / (h + J); a body with no joint releases 0."""
    m, r, ic, arm = 2.0, 0.3, 0.05, 0.04
    xml = f"""<mujoco><worldbody><body name="base"><freejoint/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <body name="arm"><joint name="hinge" axis="0 0 1" armature="{arm}"/>
        <inertial pos="{r} 0 0.1" mass="{m}" diaginertia="{ic} {ic} {ic}"/></body>
      <body name="lump" pos="0 0.2 0"><inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/></body>
    </body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    h = ic + m * r * r
    assert T.released_yaw_inertia(model, data, "arm") == pytest.approx(h * h / (h + arm), rel=1e-12)
    assert T.released_yaw_inertia(model, data, "lump") == 0.0
    # the same hinge released along y: a push of O along y carries the CoM (r off the axis) along the hinge's
    # tangent, coupling m r; along x (radial) nothing
    released = T.released_inertia(model, data, "arm")
    assert released[4, 4] == pytest.approx((m * r) ** 2 / (h + arm), rel=1e-12)
    assert released[3, 3] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(released, released.T, atol=1e-15)


def test_emulator_stator_matches_the_released_yaw_inertia():
    """The emulator (default: matched stator) releases the upper body's yaw inertia, by the closed form of
    :func:`emulator_design` and by the Schur complement of its model; mass, CoM and composite inertia at rest
    stay the upper body's (the stator only splits the platform link); the GSE's yaw inertia is the turning part."""
    fm, fd, _ = _nominal_full()  # the pose the emulator is sized at
    model = build_hoap3_model("emulator")
    data = mujoco.MjData(model)
    target = T.released_yaw_inertia(fm, fd, "chest")
    assert T.released_yaw_inertia(model, data, "chest") == pytest.approx(target, rel=1e-9)
    ub = T.upper_body_inertia(fm, fd, "chest")
    design = T.emulator_design(ub, released_yaw=target)
    prm, share = design.params, design.stator_mass / (design.params.m12)
    assert 0.0 < share < 1.0
    dx, dy = prm.offset
    closed = prm.inertia + prm.m5 * dx * dx + prm.m3 * dy * dy  # turning inertia + the sliders along the tangent
    assert closed == pytest.approx(target, rel=1e-9)
    turning = T.upper_body_inertia(model, data, "torso_platform").inertia[2, 2]  # about the yaw axis
    assert turning == pytest.approx(prm.inertia, rel=1e-9)
    rigid = T.upper_body_inertia(fm, fd, "chest")
    emu = T.upper_body_inertia(model, data, "chest")
    assert emu.mass == pytest.approx(rigid.mass, rel=1e-12)
    np.testing.assert_allclose(emu.com, rigid.com, atol=1e-12)
    np.testing.assert_allclose(np.diag(emu.inertia), np.diag(rigid.inertia), rtol=1e-9)
    # no stator: the whole platform turns, and the emulator releases more yaw inertia than the upper body
    plain = T.emulator_design(ub, stator=0.0)
    assert plain.stator_mass == 0.0 and plain.params.inertia > prm.inertia
    with pytest.raises(ValueError, match="stator"):
        T.emulator_design(ub, stator=1.0)


def test_torso_option_errors():
    with pytest.raises(ValueError, match=r"emulator_control='policy' is only allowed with torso='emulator'"):
        build_hoap3_model("full", emulator_control="policy")
    with pytest.raises(ValueError, match=r"emulator_control='wobble'.*'trajectory', 'policy'"):
        build_hoap3_model("emulator", emulator_control="wobble")
    with pytest.raises(ValueError, match=r"torso='lumped'.*'full', 'rigid', 'emulator'"):
        build_hoap3_model("lumped")
    with pytest.raises(ValueError, match=r"torso='half'.*'full', 'rigid', 'emulator'"):
        T.apply_torso(mujoco.MjSpec.from_file(str(HOAP3_ASSET)), "half", "chest")


def _fixed_base_emulator(actuation: str = "torque") -> tuple[mujoco.MjModel, T.EmulatorDesign]:
    """HOAP-3 with its pelvis welded to the world (the free joint removed) and the emulator on the waist."""
    spec = mujoco.MjSpec.from_file(str(HOAP3_ASSET))
    spec_to_radians(spec)
    spec.delete(spec.joint("root"))
    design = T.emulator_torso(spec, "chest", control="policy", actuation=actuation)
    return spec.compile(), design


def _sinusoids(t: np.ndarray, amp: np.ndarray, omega: np.ndarray, phase: np.ndarray, mean: np.ndarray):
    arg = omega * t[:, None] + phase
    return mean + amp * np.sin(arg), amp * omega * np.cos(arg), -amp * omega**2 * np.sin(arg)


def _emulator_indices(model: mujoco.MjModel) -> tuple[list[int], list[int]]:
    ids = [model.joint(j).id for j in T.EMULATOR_JOINTS]
    return [model.jnt_qposadr[i] for i in ids], [model.jnt_dofadr[i] for i in ids]


def _printed_my(q, qd, qdd, prm: RPPPParams) -> np.ndarray:
    """The paper's printed RPPP My (minus before the m5 term) in these axes (its My is our Mz)."""
    w = rppp_wrench(q, qd, qdd, prm)
    m5_term = prm.m5 * (q[:, 3] ** 2 * qdd[:, 0] + 2.0 * qd[:, 0] * q[:, 3] * qd[:, 3])
    return w[:, 5] - 2.0 * m5_term


def test_analytic_rppp_wrench_equals_mujoco_sensors():
    """The key check: random smooth joint motions of the emulator on a fixed base; MuJoCo inverse dynamics gives
    the sensor wrench, which must equal :func:`rppp_wrench` in all six components (the same sign convention:
    force and moment of the base on the upper body)."""
    model, design = _fixed_base_emulator()
    data = mujoco.MjData(model)
    qadr, dadr = _emulator_indices(model)
    rng = np.random.default_rng(7)
    ranges = np.array([design.ranges[j] for j in T.EMULATOR_JOINTS])
    t = np.linspace(0.0, 3.0, 301)
    mean = rng.uniform(-0.3, 0.3, 4) * ranges
    mean[3] = 0.6 * ranges[3]  # the lateral slider well off the axis: its m5 q4^2 term of Mz is large
    q, qd, qdd = _sinusoids(t, rng.uniform(0.2, 0.35, 4) * ranges, rng.uniform(3.0, 12.0, 4),
                            rng.uniform(0, 2 * np.pi, 4), mean)
    sim = np.empty((t.size, 6))
    for k in range(t.size):
        data.qpos[qadr], data.qvel[dadr], data.qacc[:] = q[k], qd[k], 0.0
        data.qacc[dadr] = qdd[k]
        mujoco.mj_inverse(model, data)
        sim[k] = _wrench(data)
    analytic = rppp_wrench(q, qd, qdd, design.params)
    scale = np.max(np.abs(sim - sim.mean(axis=0)), axis=0)
    assert np.all(scale > 1e-3)  # every component is exercised
    np.testing.assert_allclose(analytic, sim, rtol=0.0, atol=1e-9 * max(1.0, float(np.abs(sim).max())))
    # the paper's printed sign of the m5 term of its My (our Mz) disagrees with MuJoCo; the corrected one agrees
    printed = _printed_my(q, qd, qdd, design.params)
    assert np.max(np.abs(printed - sim[:, 5])) > 0.1 * scale[5]
    assert np.max(np.abs(analytic[:, 5] - sim[:, 5])) < 1e-9 * scale[5] + 1e-12


def test_analytic_wrench_in_forward_simulation():
    """Forward dynamics too: servo-driven emulator on the fixed base, sensors vs the analytic wrench of the
    simulated (q, qd, qacc) at each step."""
    spec = mujoco.MjSpec.from_file(str(HOAP3_ASSET))
    spec_to_radians(spec)
    spec.delete(spec.joint("root"))
    design = T.emulator_torso(spec, "chest", control="trajectory")
    model = spec.compile()
    data = mujoco.MjData(model)
    qadr, dadr = _emulator_indices(model)
    acts = [model.actuator(T.trajectory_actuator(j)).id for j in T.EMULATOR_JOINTS]
    ranges = np.array([design.ranges[j] for j in T.EMULATOR_JOINTS])
    worst = 0.0
    omega = np.array([5.0, 7.0, 9.0, 6.0])
    for k in range(400):
        tk = k * model.opt.timestep
        data.ctrl[acts] = 0.5 * ranges * omega * np.cos(omega * tk)  # the target's rate: target 0.5 r sin(w t)
        mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        w = rppp_wrench(data.qpos[qadr][None], data.qvel[dadr][None], data.qacc[dadr][None], design.params)[0]
        worst = max(worst, float(np.max(np.abs(w - _wrench(data)))))
    assert worst < 1e-8
    assert np.max(np.abs(data.qpos[qadr])) > 0.1 * ranges.min()  # the servos did move the joints


def test_rr_wrench_equals_mujoco_sensors():
    """The RR's Newton-Euler wrench (:func:`rr_wrench`, paper Table 1) against MuJoCo inverse dynamics of the same
    two-link chain on a fixed base."""
    prm = RRParams()
    spec = mujoco.MjSpec()
    base = spec.worldbody.add_body(name="base")
    base.add_site(name="o")
    yaw = base.add_body(name="yaw", pos=[0, 0, prm.a])
    yaw.explicitinertial, yaw.mass, yaw.inertia = True, prm.m12, [0.5 * prm.i2z, 0.5 * prm.i2z, prm.i2z]
    yaw.add_joint(name="q1", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    link = yaw.add_body(name="link3")
    link.explicitinertial, link.mass, link.ipos, link.inertia = True, prm.m3, [0, 0, prm.b], list(prm.i3)
    link.add_joint(name="q2", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
    for name, kind in (("f", mujoco.mjtSensor.mjSENS_FORCE), ("t", mujoco.mjtSensor.mjSENS_TORQUE)):
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="o")
    model = spec.compile()
    data = mujoco.MjData(model)
    t = np.linspace(0.0, 2.0, 101)
    q, qd, qdd = _sinusoids(t, np.array([0.4, 0.6]), np.array([4.0, 7.0]), np.array([0.2, 1.1]), np.array([0.1, -0.2]))
    sim = np.empty((t.size, 6))
    for k in range(t.size):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[k], qd[k], qdd[k]
        mujoco.mj_inverse(model, data)
        sim[k] = np.concatenate([data.sensor("f").data, data.sensor("t").data])
    np.testing.assert_allclose(rr_wrench(q, qd, qdd, prm), sim, rtol=0.0, atol=1e-9)


def test_paper_axes_round_trip_and_mapping():
    rng = np.random.default_rng(1)
    w = rng.normal(size=(5, 6))
    np.testing.assert_allclose(package_to_paper(paper_to_package(w)), w, atol=1e-15)
    pkg = paper_to_package(w)
    for i, name in enumerate(COMPONENTS):
        paper_name, sign = PAPER_COMPONENT[name]
        np.testing.assert_allclose(pkg[:, i], sign * w[:, "Fx Fy Fz Mx My Mz".split().index(paper_name)])
    # the paper's printed Fx, Fz with its q4 (to the right, = -q4 here) equal ours after the change of axes
    prm = RPPPParams()
    q, qd, qdd = (rng.normal(size=(5, 4)) * 0.3 for _ in range(3))
    ours = package_to_paper(rppp_wrench(q, qd, qdd, prm))
    q1, w1, al = q[:, 0], qd[:, 0], qdd[:, 0]
    q2, v2, a2 = q[:, 1], qd[:, 1], qdd[:, 1]
    q4, v4, a4 = -q[:, 3], -qd[:, 3], -qdd[:, 3]
    fx = prm.m3 * ((a2 - q2 * w1**2) * np.cos(q1) - (q2 * al + 2 * w1 * v2) * np.sin(q1)) + prm.m5 * (
        (a4 - q4 * w1**2) * np.sin(q1) + (q4 * al + 2 * w1 * v4) * np.cos(q1))
    fz = -prm.m3 * ((a2 - q2 * w1**2) * np.sin(q1) + (q2 * al + 2 * w1 * v2) * np.cos(q1)) + prm.m5 * (
        (a4 - q4 * w1**2) * np.cos(q1) - (q4 * al + 2 * w1 * v4) * np.sin(q1))
    np.testing.assert_allclose(ours[:, 0], fx, atol=1e-12)
    np.testing.assert_allclose(ours[:, 2], fz, atol=1e-12)
    np.testing.assert_allclose(ours[:, 1], prm.mass * GRAVITY + prm.m4 * qdd[:, 2], atol=1e-12)


def _periodic_trajectory(period: float, n: int, prm: RPPPParams, seed: int = 3):
    """Known periodic RPPP joint motions (two harmonics each) and their wrench."""
    t = np.arange(n) * (period / n)
    rng = np.random.default_rng(seed)
    w0 = 2 * np.pi / period
    amp = np.array([0.15, 0.08, 0.05, 0.1])
    mean = np.array([0.05, 0.02, -0.01, 0.03])
    q, qd, qdd = _sinusoids(t, amp, np.array([w0, 2 * w0, 2 * w0, w0]), rng.uniform(0, 6, 4), mean)
    q2, qd2, qdd2 = _sinusoids(t, 0.3 * amp, np.array([2 * w0, 3 * w0, 4 * w0, 3 * w0]), rng.uniform(0, 6, 4), 0.0)
    q, qd, qdd = q + q2, qd + qd2, qdd + qdd2
    return t, q, qd, qdd, rppp_wrench(q, qd, qdd, prm), mean


def test_gse_round_trip():
    prm = RPPPParams(offset=(0.03, -0.02))
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.normal(size=(50, 4)) * 0.2 for _ in range(3))
    w = rppp_wrench(q, qd, qdd, prm)
    np.testing.assert_allclose(rppp_accelerations(q, qd, w, prm), qdd, atol=1e-10)


def test_inverse_problem_recovers_known_periodic_trajectories():
    prm = RPPPParams()
    period = 1.2  # the paper's gait period
    t, q, qd, qdd, w, mean = _periodic_trajectory(period, 600, prm)
    sol = solve_inverse(w, period / 600, "RPPP", prm, drift="periodic", q_mean=mean)
    np.testing.assert_allclose(sol.q, q, atol=1e-9)
    np.testing.assert_allclose(sol.qd, qd, atol=1e-7)
    np.testing.assert_allclose(sol.drift, 0.0, atol=1e-8)
    # the forward GSE (RK4) from the true initial state follows the same trajectory over a period
    fwd = solve_inverse(w, period / 600, "RPPP", prm, drift="none", x0=(q[0], qd[0]))
    np.testing.assert_allclose(fwd.q, q, atol=2e-4)


def test_drift_control_with_a_biased_input():
    """A constant 2 N offset on Fx (a sensor bias) makes the plain double integration run away; the
    periodicity enforcement absorbs it (its drift = the bias / m3) and the washout keeps the motion bounded."""
    prm = RPPPParams()
    period, n = 1.2, 300
    _, q, _, _, w, mean = _periodic_trajectory(period, n, prm)
    w = np.tile(w, (4, 1))  # four gait periods
    w[:, 0] += 2.0
    dt = period / n
    plain = solve_inverse(w, dt, "RPPP", prm, drift="none", x0=(q[0], np.zeros(4)))
    assert np.ptp(plain.q[:, 1]) > 1.0  # metres: out of any range
    periodic = solve_inverse(w, dt, "RPPP", prm, drift="periodic", q_mean=mean)
    # the bias acts along the turning platform's x1 (q1 stays within 0.25 rad): drift ~ 2 N / m3
    assert periodic.drift[1] == pytest.approx(2.0 / prm.m3, rel=1e-2)
    np.testing.assert_allclose(periodic.q, np.tile(q, (4, 1)), atol=5e-3)  # the bias, rotated, moves q4 a little
    # the washout turns the constant acceleration bias b into a bounded offset b / wc^2 (no runaway)
    wc = 2 * np.pi * 0.2
    washout = solve_inverse(w, dt, "RPPP", prm, drift="highpass", q_mean=mean, cutoff_hz=0.2)
    offset = washout.q[-n:, 1].mean() - mean[1]
    assert offset == pytest.approx(periodic.drift[1] / wc**2, rel=0.1)
    assert np.ptp(washout.q[-n:, 1]) < 1.2 * np.ptp(q[:, 1])
    with pytest.raises(ValueError, match="cutoff_hz"):
        solve_inverse(w, dt, "RPPP", prm, drift="highpass")
    with pytest.raises(ValueError, match=r"drift='up'.*'periodic'"):
        solve_inverse(w, dt, "RPPP", prm, drift="up")


def test_fit_couplings():
    rng = np.random.default_rng(2)
    n = 2000
    w = rng.normal(size=(n, 6)) * 50.0
    fz_paper = -w[:, 1]
    w[:, 3] = 0.6 * fz_paper + 3.0 + rng.normal(size=n) * 0.5  # Mx = k1 Fz + static
    w[:, 4] = -(-0.4 * w[:, 0] - 1.0)  # paper Mz = -My = k2 Fx + c
    fit = fit_couplings(w)
    assert fit["k1"] == pytest.approx(0.6, abs=2e-3) and fit["r2_k1"] > 0.999
    assert fit["k2"] == pytest.approx(-0.4, abs=1e-12) and fit["r2_k2"] == pytest.approx(1.0, abs=1e-12)
    # a single-harmonic lateral slider motion at w gives the pendulum-like coupling k1 = a + g / w^2
    prm = RPPPParams()
    t = np.linspace(0, 1.2, 500)
    om = 2 * np.pi / 1.2
    z = np.zeros((t.size, 4))
    q, qd, qdd = z.copy(), z.copy(), z.copy()
    q[:, 3], qd[:, 3], qdd[:, 3] = 0.1 * np.sin(om * t), 0.1 * om * np.cos(om * t), -0.1 * om**2 * np.sin(om * t)
    fit = fit_couplings(rppp_wrench(q, qd, qdd, prm))
    assert fit["k1"] == pytest.approx(prm.a + GRAVITY / om**2, rel=1e-9)


def test_reproduction_table_matches_the_paper():
    """RR (inputs My, Mz) reproduces My, Mz and Fx; RPP (inputs My, Fy, Fz) reproduces My, Fy, Fz and Mx; RPPP
    reproduces all six (paper sections 4.1-4.3; component names in the paper's axes).

    The synthetic torso wrench is that of known RPPP motions: lateral sway at the stride frequency w0, fore-aft
    and vertical motion at the step frequency 2 w0 (stride 1.2 s, the paper's gait period), a small yaw.  A
    mechanism reproduces a coupled component only if its parameters give the wrench's coupling (the paper tunes
    them so, its section 3).  For a single harmonic at w the moment / force ratio is ``h + g / w^2`` with
    ``h = a`` for a slider at height a (RPP, RPPP) and ``h = a + b + I3z / (m3 b) = 0.75 m`` for the RR pendulum
    of Table 1 (I3z: the paper's inertia about the lateral pitch axis).  With the tables as printed the two
    differ by 0.4 m at every frequency, so the sliders' height is set to a = 0.75 m here (RPP and RPPP, the
    other parameters from Tables 2-3): then all three share the couplings.  Table 2's RPP masses sum to 47 kg,
    7 kg short of the 54 kg upper body whose vertical force its Fig. 7 reproduces; its platform gets the missing
    7 kg here (m1 + m2 = 42 kg), else the weight offset shows as an Fy error (checked at the end)."""
    h = 0.1 + 0.25 + 3.0 / (30.0 * 0.25)
    prm = RPPPParams(a=h)
    period, n = 1.2, 600
    t = np.arange(n) * (period / n)
    w0 = 2 * math.pi / period
    amp = np.array([0.03, 60.0 / (prm.m3 * (2 * w0) ** 2), 40.0 / (prm.m4 * (2 * w0) ** 2),
                    30.0 / (prm.m5 * w0**2)])
    q, qd, qdd = _sinusoids(t, amp, np.array([w0, 2 * w0, 2 * w0, w0]), np.array([0.3, 0.0, 1.0, 0.5]), 0.0)
    target = rppp_wrench(q, qd, qdd, prm)
    rpp = RPPParams(a=h, m12=42.0)
    table = reproduction_table(target, period / n, {"RPPP": prm, "RPP": rpp})
    paper = {m: {PAPER_COMPONENT[c][0]: e for c, e in row.items()} for m, row in table.items()}
    good, bad = 0.05, 0.5
    assert all(paper["RR"][c] < good for c in ("My", "Mz", "Fx")), paper["RR"]
    assert all(paper["RR"][c] > bad for c in ("Fy", "Fz")), paper["RR"]
    assert all(paper["RPP"][c] < good for c in ("My", "Fy", "Fz", "Mx")), paper["RPP"]
    assert all(paper["RPP"][c] > bad for c in ("Fx", "Mz")), paper["RPP"]
    assert all(e < 1e-6 for e in paper["RPPP"].values()), paper["RPPP"]
    # with Table 3's a = 0.35 m the RR's Fx comes out at (0.35 + g/w^2) / (0.75 + g/w^2) of the target's
    low = rppp_wrench(q, qd, qdd, RPPPParams())
    rr = reproduction_table(low, period / n)["RR"]
    assert rr["Fx"] > 0.3
    # Table 2 as printed (47 kg): the periodicity enforcement removes a 7 g / m3 = 9.81 m/s^2 mean acceleration
    # of the vertical slider and the paper's Fy is off by the missing weight
    errors, sol = reproduction_errors(target, period / n, "RPP", RPPParams(a=h))
    assert sol.drift[1] == pytest.approx(7.0 * GRAVITY / 7.0, rel=1e-9)
    assert errors["Fz"] > 1.0


def test_teo_variants_on_its_asset():
    """TEO's trunk-yaw subtree (trunk, arms, head) as rigid / emulator on a spec of TEO's asset."""
    def spec() -> mujoco.MjSpec:
        s = mujoco.MjSpec.from_file(str(TEO_ASSET))
        spec_to_radians(s)
        return s

    full = spec()
    T.teo_torso(full, "full")
    fm = full.compile()
    fd = mujoco.MjData(fm)
    mujoco.mj_kinematics(fm, fd)
    mass, com, inertia = _composite(fm, fd, T.TEO_WAIST_BODY)
    rigid = spec()
    ub = T.teo_torso(rigid, "rigid")
    rm = rigid.compile()
    rd = mujoco.MjData(rm)
    mujoco.mj_kinematics(rm, rd)
    bid = rm.body(T.TEO_WAIST_BODY).id
    assert rm.body_mass[bid] == pytest.approx(mass, rel=1e-12) and ub.mass == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(rd.xipos[bid] - rd.xpos[bid], com, atol=1e-12)
    rot = rd.ximat[bid].reshape(3, 3)
    shift = mass * (com @ com * np.eye(3) - np.outer(com, com))  # parallel axes, CoM -> waist point
    np.testing.assert_allclose(rot @ np.diag(rm.body_inertia[bid]) @ rot.T + shift, inertia, atol=1e-10)
    assert rm.site("imu").bodyid[0] == bid
    emu = spec()
    design = T.teo_torso(emu, "emulator", emulator_control="policy")
    em = emu.compile()
    assert design.params.mass == pytest.approx(mass, rel=1e-12)
    assert design.params.a == pytest.approx(com[2], rel=1e-12)
    assert em.body_subtreemass[0] == pytest.approx(fm.body_subtreemass[0], rel=1e-12)
    for j in T.EMULATOR_JOINTS:
        em.actuator(j)


# --- the walking envs' torso options ---------------------------------------------------------------------------

HOAP3_WALK = "biped_envs/HOAP3Walk-v0"
TEO_WALK = "biped_envs/TEOWalk-v0"
#: every torso option of the walking envs: (kwargs, action dim, observation blocks beyond the default layout)
WALK_TORSO_OPTIONS = (
    ({"torso": "full"}, 28, ()),
    ({"torso": "full", "upper_body_motion": "gait"}, 25, ()),
    ({"torso": "rigid"}, 12, ()),
    ({"torso": "emulator"}, 12, ()),
    ({"torso": "emulator", "emulator_control": "policy"}, 16, ("emulator_q", "emulator_qd")),
)


@pytest.mark.parametrize("kwargs", [
    ({"torso": "soft"}, ("torso", "'soft'", "full", "rigid", "emulator")),
    ({"emulator_control": "policy"}, ("emulator_control", "'policy'", "torso='emulator'")),
    ({"torso": "rigid", "emulator_control": "trajectory"}, ("emulator_control", "torso='rigid'")),
    ({"torso": "emulator", "emulator_control": "joystick"}, ("emulator_control", "joystick", "'trajectory', 'policy'")),
    ({"torso": "rigid", "upper_body_motion": "gait"}, ("upper_body_motion", "torso='full'")),
    ({"upper_body_motion": "dance"}, ("upper_body_motion", "dance", "'policy', 'gait'")),
    ({"arm_swing_deg": 10.0}, ("arm_swing_deg", "upper_body_motion='gait'")),
    ({"upper_body_motion": "gait", "trunk_yaw_deg": 5.0}, ("trunk_yaw_deg", "no joint", "arm_swing_deg")),
    ({"torso": "emulator", "emulator_control": "policy", "emulator_trajectory": {"t": [0, 1], "q": [[0] * 4] * 2}},
     ("emulator_trajectory", "'trajectory'")),
    ({"torso": "emulator", "emulator_trajectory": {"t": [0, 1], "q": [[0] * 3] * 2}}, ("'q'", "(2, 4)")),
], ids=lambda kw: "-".join(f"{k}={v}" for k, v in kw[0].items())[:60])
def test_walk_torso_option_errors(kwargs):
    """Bad torso kwargs fail at construction, naming the parameter, the value and what is allowed."""
    kw, words = kwargs
    with pytest.raises(ValueError) as err:
        gym.make(HOAP3_WALK, **kw)
    for word in words:
        assert word in str(err.value), (word, str(err.value))


def test_teo_walk_torso_option_errors():
    """TEO's full torso carries its arms and neck: arm swing is a gait amplitude there, as on HOAP-3."""
    env = gym.make(TEO_WALK, upper_body_motion="gait", arm_swing_deg=10.0)
    assert env.unwrapped.task.torso_options.amplitudes_deg == {"arm_swing": 10.0, "trunk_yaw": 8.0,
                                                               "trunk_pitch": 2.0}
    env.close()
    with pytest.raises(ValueError, match="arm_swing_deg=10.0 needs upper_body_motion='gait'"):
        gym.make(TEO_WALK, arm_swing_deg=10.0)
    with pytest.raises(ValueError, match="emulator_control='trajectory' is only allowed with torso='emulator'"):
        gym.make(TEO_WALK, torso="full", emulator_control="trajectory")


@pytest.mark.parametrize("option", WALK_TORSO_OPTIONS, ids=lambda o: "-".join(map(str, o[0].values())))
def test_walk_torso_option_layouts_and_steps(option):
    """Each option builds, its action and observation layouts cover the spaces, and zmp-preview steps it."""
    from agents.registry import make_policy

    kw, n_action, extra = option
    env = gym.make(HOAP3_WALK, reset_noise_deg=0.0, **kw)
    task = env.unwrapped.task
    assert env.action_space.shape == (n_action,) and len(task.action_names) == n_action
    n_emulator = 4 if extra else 0
    assert task.action_layout["robot"] == slice(0, n_action - n_emulator)
    assert task.action_layout.get("emulator", slice(n_action, n_action)) == slice(n_action - n_emulator, n_action)
    blocks = list(task.obs_layout)
    assert blocks[len(blocks) - len(extra):] == list(extra) and ("emulator_q" in blocks) == bool(extra)
    assert max(s.stop for s in task.obs_layout.values()) == env.observation_space.shape[0]
    if "emulator" in task.action_layout:
        assert [task.action_names[i] for i in range(12, 16)] == list(T.EMULATOR_JOINTS)
    policy = make_policy("zmp-preview", env)
    obs, _ = env.reset(seed=0)
    for k in range(5):
        action, _ = policy.predict(obs, None, np.array([k == 0]))
        obs, _, terminated, _, _ = env.step(action)
        assert not terminated
    ctrl = env.unwrapped.core.state.prev_ctrl[0]
    assert ctrl.shape == (task.model.nu,)
    np.testing.assert_array_equal(ctrl[task.drive.action_actuators], np.clip(action, -1, 1))
    env.close()


def test_gait_motion_and_emulator_trajectory_drive_the_servos():
    """upper_body_motion='gait' swings the arms in anti-phase with the legs; an emulator trajectory becomes the
    servo target u = q + (kv/kp) qd + (m qdd + g)/kp at each tick, ramped by the ctrl (its rate) in between
    (checked against the servo's own force law, g the vertical slider's weight)."""
    env = gym.make(HOAP3_WALK, upper_body_motion="gait", arm_swing_deg=20.0, trunk_pitch_deg=0.0)
    task = env.unwrapped.task
    table = task.drive.ctrl_table
    names = [task.model.actuator(i).name for i in range(task.model.nu)]
    right, left = (table[:, names.index(f"{s}_shoulder_pitch")] for s in ("right", "left"))
    feet = task.pattern["feet_pos"]
    lead = feet[:, 1, 0] - feet[:, 0, 0]  # left foot ahead: the right arm swings forward (pitch -)
    k = int(np.argmax(lead))
    assert right[k] < right[0] < right[int(np.argmin(lead))] and left[k] > left[0]
    np.testing.assert_allclose(table[:, names.index("waist_pitch")], table[0, names.index("waist_pitch")])
    env.close()

    period, n = 1.2, 120
    t = np.arange(n) * period / n
    w = 2 * np.pi / period
    q = np.stack([0.1 * np.sin(w * t), 0.01 * np.cos(w * t), 0.005 * np.sin(2 * w * t), 0.01 * np.sin(w * t)], 1)
    qd = np.stack([0.1 * w * np.cos(w * t), -0.01 * w * np.sin(w * t), 0.01 * w * np.cos(2 * w * t),
                   0.01 * w * np.cos(w * t)], 1)
    qdd = np.stack([-0.1 * w * w * np.sin(w * t), -0.01 * w * w * np.cos(w * t), -0.02 * w * w * np.sin(2 * w * t),
                    -0.01 * w * w * np.sin(w * t)], 1)
    env = gym.make(HOAP3_WALK, torso="emulator",
                   emulator_trajectory={"t": t, "q": q, "qd": qd, "qdd": qdd, "period": period})
    task = env.unwrapped.task
    model = task.model
    cols = [[model.actuator(i).name for i in range(model.nu)].index(T.trajectory_actuator(j))
            for j in T.EMULATOR_JOINTS]
    k = 37  # the servo target at tick k: its rate (ctrl) integrated over the control steps from reset (target 0)
    tm = k * task.dt % period
    ref = np.array([np.interp(tm, np.append(t, period), np.append(x[:, j], x[0, j]))
                    for x in (q, qd, qdd) for j in range(4)]).reshape(3, 4)
    u = task.dt * task.drive.ctrl_table[:k, cols].sum(axis=0)
    rest = mujoco.MjData(model)
    mujoco.mj_kinematics(model, rest)
    design_mass = [T.upper_body_inertia(model, rest, "torso_platform").inertia[2, 2]]  # the turning inertia
    for i, joint in enumerate(T.EMULATOR_JOINTS):
        act = model.actuator(T.trajectory_actuator(joint))
        kp, kv = act.gainprm[0], -act.biasprm[2]
        if i > 0:  # the slider's mass; the vertical slider also carries its weight m4 g (pelvis upright)
            m = model.body_mass[model.body(f"{joint}_slider").id]
            weight = m * -model.opt.gravity[2] if joint == "torso_vertical" else 0.0
            assert u[i] == pytest.approx(ref[0, i] + kv / kp * ref[1, i] + (m * ref[2, i] + weight) / kp,
                                         rel=1e-6, abs=1e-9)
        else:  # the yaw: the turning platform's inertia about the axis (the emulator design's I at q = 0)
            assert u[i] == pytest.approx(ref[0, i] + kv / kp * ref[1, i] + design_mass[0] / kp * ref[2, i],
                                         rel=1e-6)
    env.close()


def _nominal_full() -> tuple[mujoco.MjModel, mujoco.MjData, str]:
    from biped_envs.robots.hoap3 import HOAP3_SPEC
    model = build_hoap3_model("full")
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    for j in HOAP3_ARM_JOINTS + HOAP3_TRUNK_JOINTS + HOAP3_HEAD_JOINTS:
        data.qpos[model.jnt_qposadr[model.joint(j).id]] = HOAP3_SPEC.nominal_pose[j]
    mujoco.mj_kinematics(model, data)
    return model, data, "chest"


def test_teo_builder_torso_variants():
    """build_teo_model(torso=...): the rigid torso has the full upper body's mass, CoM and inertia about the
    waist, the emulator the upper body's mass (and the whole robot's), every variant the waist wrench sensor."""
    from biped_envs.robots.teo import build_teo_model

    models = {v: build_teo_model("articulated", torso=v) for v in T.TORSO_VARIANTS}
    base = build_teo_model("articulated")
    props = {}
    for v, m in models.items():
        d = mujoco.MjData(m)
        d.qpos[:] = m.qpos0
        mujoco.mj_kinematics(m, d)
        props[v] = T.upper_body_inertia(m, d, T.TEO_WAIST_BODY)
        assert m.body_subtreemass[0] == pytest.approx(base.body_subtreemass[0], rel=1e-12)
        assert m.sensor(T.FORCE_SENSOR).dim[0] == 3 and m.sensor(T.TORQUE_SENSOR).dim[0] == 3
    full, rigid, emu = props["full"], props["rigid"], props["emulator"]
    assert rigid.mass == pytest.approx(full.mass, rel=1e-12) and emu.mass == pytest.approx(full.mass, rel=1e-12)
    np.testing.assert_allclose(rigid.com, full.com, atol=1e-12)
    np.testing.assert_allclose(rigid.inertia, full.inertia, atol=1e-10)
    np.testing.assert_allclose(emu.com, full.com, atol=1e-12)  # the emulator's rest CoM is the upper body's
    assert models["rigid"].nu == 12 and models["emulator"].nu == 16 and models["full"].nu == 28
    assert build_teo_model("articulated", torso="emulator", emulator_control="policy").actuator(
        "torso_yaw").name == "torso_yaw"
    for upper_body in ("rigid", "trunk_joints"):
        with pytest.raises(ValueError, match="upper_body='articulated'"):
            build_teo_model(upper_body, torso="rigid")
    with pytest.raises(ValueError, match="emulator_control='policy' is only allowed with torso='emulator'"):
        build_teo_model("articulated", emulator_control="policy")


def test_periodic_inverse_without_a_bounded_solution_raises():
    """The RR's periodic inverse problem: a small vertical moment gives a small yaw; one that would need turns of
    several radians (with a pitch moment coupling the links) has no bounded periodic solution, a clear error
    instead of a singular solve or NaNs."""
    from biped_envs.torso_wrench import NoPeriodicSolution, RRParams

    t = np.arange(400) * 0.0025  # one 1 s period
    w = np.zeros((400, 6))
    w[:, 2] = 54.0 * GRAVITY
    w[:, 4] = 20.0 * np.sin(4 * np.pi * t)
    w[:, 5] = 10.0 * np.sin(2 * np.pi * t)
    assert np.abs(solve_inverse(w, 0.0025, "RR", RRParams(), drift="periodic").q).max() < 0.1
    w[:, 5] = 300.0 * np.sin(2 * np.pi * t)
    with pytest.raises(NoPeriodicSolution, match="diverged.*no bounded periodic solution"):
        solve_inverse(w, 0.0025, "RR", RRParams(), drift="periodic")


def test_rppp_inverse_from_first_integrals():
    """rppp_inverse_momentum recovers known joint trajectories from the emulator's own CoM offset and vertical
    angular momentum, and its wrench then equals the original one in the GSE's four inputs."""
    from biped_envs.torso_wrench import rppp_inverse_momentum

    prm = RPPPParams.scaled(5.0, 0.08, (-0.04, 0.01))
    n, period = 4000, 2.4
    dt = period / n
    t = np.arange(n) * dt
    w = 2 * np.pi / period
    q = np.stack([0.3 * np.sin(w * t) ** 2 * np.sign(np.sin(w * t)), 0.03 * np.sin(w * t + 0.3),
                  0.02 * np.sin(2 * w * t), 0.01 * np.cos(w * t) - 0.01], axis=1)
    q[:, 0] = 0.3 * np.sin(w * t)
    qd = np.gradient(q, dt, axis=0)
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    dc = np.stack([prm.m3 * q[:, 1] * c - prm.m5 * q[:, 3] * s, prm.m3 * q[:, 1] * s + prm.m5 * q[:, 3] * c,
                   prm.m4 * q[:, 2]], axis=1) / prm.mass
    dx, dy = prm.offset
    dcd = np.gradient(dc, dt, axis=0)
    lz = (prm.inertia + prm.m3 * q[:, 1] ** 2 + prm.m5 * q[:, 3] ** 2) * qd[:, 0] \
        + prm.mass * (dx * dcd[:, 1] - dy * dcd[:, 0])
    got = rppp_inverse_momentum(dc, lz, dt, prm)
    np.testing.assert_allclose(got, q, atol=2e-6)
    inner = slice(5, -5)
    qdd = np.gradient(qd, dt, axis=0)
    gd = np.gradient(got, dt, axis=0)
    a = rppp_wrench(q, qd, qdd, prm)[inner]
    b = rppp_wrench(got, gd, np.gradient(gd, dt, axis=0), prm)[inner]
    for comp in ("Fx", "Fy", "Fz", "Mz"):  # the inputs (the paper's Fx, Fz, Fy, My)
        i = COMPONENTS.index(comp)
        assert np.sqrt(np.mean((a[:, i] - b[:, i]) ** 2)) < 1e-3 * (np.std(a[:, i]) + 1e-9), comp


@pytest.mark.slow
@pytest.mark.parametrize("option", WALK_TORSO_OPTIONS, ids=lambda o: "-".join(map(str, o[0].values())))
def test_zmp_preview_walks_with_every_torso(option):
    """HOAP3Walk with zmp-preview completes its 12 steps without a fall under every torso option."""
    from agents.registry import make_policy

    env = gym.make(HOAP3_WALK, reset_noise_deg=0.0, **option[0])
    policy = make_policy("zmp-preview", env)
    obs, _ = env.reset(seed=0)
    start = True
    while True:
        action, _ = policy.predict(obs, None, np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert not terminated and info["steps_completed"] >= 12
    env.close()


def test_paper_torso_walk_kwargs():
    """HOAP-3's paper-torso walks run at the thesis walk's CoM height (within its knees' torque), TEO's at its
    env's default; ``com_height`` replaces either, checked like the env's."""
    from agents.experiments.reproduce.torso.runs import walk_kwargs

    assert walk_kwargs("hoap3") == {"com_height": 0.28}  # agents.experiments.reproduce.walk.walking_height()
    assert walk_kwargs("teo") == {} and walk_kwargs("teo", 0.83) == {"com_height": 0.83}
    with pytest.raises(ValueError, match="com_height=0.0"):
        walk_kwargs("hoap3", 0.0)
    with pytest.raises(ValueError, match="robot='nao'"):
        walk_kwargs("nao")


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["hoap3", "teo"])
def test_paper_torso_end_to_end(tmp_path, robot):
    """``biped reproduce paper-torso [--robot teo]``: the targets it meets (see the README's torso section)."""
    import json

    from agents.experiments.reproduce.torso import paper_torso

    paper_torso(tmp_path, progress=False, robot=robot)
    res = json.loads((tmp_path / "results.json").read_text())
    m = res["metrics"]
    # the closed loop's own sensitivity (a 0.05 % change of the full torso's motion) explains under half of the
    # emulator's closed-loop error in the components with the largest gap
    for c in ("Fx", "My", "Mz"):
        assert m[f"rel_rms_full_perturbed_{c}"] < 0.5 * m[f"rel_rms_{c}"], c
    assert max(m["emulator_tracking_rms"].values()) < 2e-3  # rad, m: the emulator follows its trajectory
    # the wrench is the sensor at every physics step (the walks' control steps replayed bitwise, else walk() raises);
    # inverse dynamics at the recorded states reproduces it, the tick's diagnostic forward pass does not
    assert m["inverse_dynamics_check"] < 1e-9
    assert max(m[f"physics_step_jump_{c}"] for c in COMPONENTS) < 0.05
    if robot == "hoap3":  # its stiff leg servos: the tick's forward pass is far off the sensor's series
        assert max(m[f"tick_forward_offset_{c}"] for c in COMPONENTS) > 5 * max(m[f"physics_step_jump_{c}"]
                                                                                  for c in COMPONENTS)
    assert res["env_kwargs"]["emulator"]["servo_interpolation"] == "linear"
    assert m["waist_inertia_max_rel_diff"] < 0.02  # the emulator's composite inertia about O: the upper body's
    # the closed-loop walk: the emulator's inputs within 10 % of the range, Mz within its coupling's residual
    assert all(m[f"rel_rms_{c}"] <= 0.10 for c in ("Fx", "Fy", "Fz", "My")), m
    assert m["rel_rms_Mz"] <= m["coupling_residual_Mz"]
    assert m["rel_rms_Mx"] <= m["coupling_residual_Mx"]
    if robot == "hoap3":  # every target of the report, both torque-limit conditions
        assert all(m["targets"].values()), m["targets"]
    # the second comparison, every torque limit x 3: no actuator at its limit in either walk, where at the robots'
    # own limits TEO's hip yaws are; HOAP-3 at its walking height (0.28 m, the thesis walk's) reaches no limit
    sat = m["saturation"]
    raised = f"torque_scale {m['unsaturated_torque_scale']:g}"
    assert all(sat[f"{w}, {raised}"]["peak_force_ratio"] < 0.8 for w in ("full", "emulator")), sat
    if robot == "hoap3":
        assert m["com_height_m"] == 0.28 and res["env_kwargs"]["full"]["com_height"] == 0.28
        assert all(v["at_limit_fraction"] == 0.0 for v in sat.values()), sat
    else:
        assert sat["full"]["at_limit_fraction"] > 0.05 and sat["full"]["actuators"], sat["full"]
    assert all(m[f"rel_rms_unsaturated_{c}"] <= 0.10 for c in ("Fx", "Fy", "Fz", "My")), m
    assert m["rel_rms_unsaturated_Mz"] <= m["coupling_residual_unsaturated_Mz"]
    if robot == "hoap3":  # unsaturated, HOAP-3's emulator meets every target, Mx included
        assert m["rel_rms_unsaturated_Mx"] <= m["coupling_residual_unsaturated_Mx"]
    else:  # TEO unsaturated: the emulator walk's heading drifts (README), Mx above its residual, below 5 %
        assert m["coupling_residual_unsaturated_Mx"] < m["rel_rms_unsaturated_Mx"] < 0.05
    # the stator: the emulator releases the upper body's yaw inertia at the waist, composite unchanged
    assert m["released_inertia_emulator"][2] == pytest.approx(m["released_inertia_full"][2], rel=1e-6)
    for key in ("k1", "k2", "r2_k1", "r2_k2", "zmp_diff_rms_mm", *(f"rel_rms_{c}" for c in COMPONENTS)):
        assert math.isfinite(m[key]), key
    assert m["k1"] > 0 and m["k2"] < 0  # the paper's signs
    for c in ("Fx", "Fy", "Fz", "My"):  # the emulator's inputs: on a fixed base and on the full walk's pelvis motion
        assert m[f"rel_rms_fixed_base_{c}"] < 0.01, c
        assert m[f"rel_rms_same_base_{c}"] <= 0.10, c
    for c in ("Mx", "Mz"):
        assert m[f"rel_rms_same_base_{c}"] <= m[f"coupling_residual_{c}"], c
        assert m[f"rel_rms_{c}"] < 0.5, c
    assert m["zmp_diff_rms_mm"] < m["zmp_rms_mm_full"]
    assert max(m["periodicity"].values()) < 0.05
    table = res["reproduction_table"]
    rr_good = ("My", "Mz", "Fx") if robot == "hoap3" else ("My", "Mz")  # TEO's RR: Fx error 0.69 of its std
    for mech, good, bad in (("RR", rr_good, ("Fy", "Fz")), ("RPP", ("My", "Fy", "Fz"), ("Fx", "Mz")),
                            ("RPPP", ("Fx", "Fy", "Fz", "My"), ())):
        assert all(table[mech][c] < 0.3 for c in good), (mech, table[mech])
        assert all(table[mech][c] > 0.5 for c in bad), (mech, table[mech])
    for name in res["figures"]:
        assert (tmp_path / name).stat().st_size > 10_000
