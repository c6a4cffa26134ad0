"""HOAP-3 model (assets/hoap3.xml + biped_envs.robots.hoap3) against the HOAP-3 instruction manual's figures.

Numbers written out below are data-sheet values (manual Tables 6.1-2, 6.4-1, 6.5-1, the mass sheet, the SL foot
constants and the FSR driver geometry); every other expectation is derived from them or from a second method.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from biped_envs.physics import (
    combine_cops,
    signed_distance_to_polygon,
    support_polygon,
    zmp_from_wrench,
)
from biped_envs.robots.hoap3 import (
    ACTUATION_OPTIONS,
    HOAP3_ASSET,
    HOAP3_FSR_SENSORS,
    HOAP3_JOINT_NAMES,
    HOAP3_JOINTS,
    HOAP3_PEAK_TORQUE,
    HOAP3_SPEC,
    NOMINAL_COM_HEIGHT,
    TORSO_OPTIONS,
    actuator_force_range,
    build_hoap3_model,
    fsr_positions,
    fsr_zmp,
    leg_pose,
    max_com_height,
    stance_for_com_height,
    standing_qpos,
)

PUB = HOAP3_SPEC.published
SIDES = ("right", "left")
G = 9.81

#: manual Table 6.4-1 (deg), right side; left hip yaw / hip roll / shoulder roll mirrored.  Shoulder pitch in the
#: manual's arm-forward convention (the model hangs the arms: q_model = q_manual - 90).
MANUAL_RANGES = {
    "right_hip_yaw": (-91, 31), "left_hip_yaw": (-31, 91),
    "right_hip_roll": (-31, 21), "left_hip_roll": (-21, 31),
    "hip_pitch": (-82, 71), "knee": (-1, 130), "ankle_pitch": (-61, 61), "ankle_roll": (-25, 25),
    "shoulder_pitch": (-91, 151), "right_shoulder_roll": (-96, 1), "left_shoulder_roll": (-1, 96),
    "shoulder_yaw": (-91, 91), "elbow": (-115, 1), "fingers": (-60, 60), "wrist_yaw": (-90, 90),
    "waist_pitch": (-1, 90), "head_pan": (-60, 60), "head_tilt": (-45, 15), "head_roll": (-15, 15),
}
#: manual Table 6.5-1 peak allowable torque (N m).
MANUAL_PEAK = {
    "hip_yaw": 3.0, "hip_roll": 4.5, "hip_pitch": 3.0, "knee": 4.5, "ankle_pitch": 4.5, "ankle_roll": 3.0,
    "shoulder_pitch": 3.0, "shoulder_roll": 3.0, "shoulder_yaw": 3.0, "elbow": 3.0, "fingers": 0.36,
    "wrist_yaw": 0.36, "waist_pitch": 4.5, "head_pan": 1.12, "head_tilt": 1.12, "head_roll": 1.12,
}


def kind(joint: str) -> str:
    return joint.split("_", 1)[1] if joint.startswith(SIDES) else joint


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return build_hoap3_model()


def zero_pose(m: mujoco.MjModel) -> mujoco.MjData:
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    d.qpos[:7] = (0.0, 0.0, PUB["pelvis_height"], 1.0, 0.0, 0.0, 0.0)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    return d


def home(m: mujoco.MjModel) -> mujoco.MjData:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return d


# --------------------------------------------------------------------------------------------------------------
# names, order, options
# --------------------------------------------------------------------------------------------------------------


def test_28_joints_in_the_manuals_order(model):
    legs = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
    arms = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "fingers", "wrist_yaw")
    expected = (
        tuple(f"{s}_{k}" for s in SIDES for k in legs)
        + tuple(f"{s}_{k}" for s in SIDES for k in arms)
        + ("waist_pitch", "head_pan", "head_tilt", "head_roll")
    )
    assert HOAP3_SPEC.joints == expected and len(expected) == 28
    assert HOAP3_SPEC.actuators == HOAP3_SPEC.joints
    assert model.nu == 28 and model.nv == 6 + 28 and model.nq == 7 + 28
    assert tuple(model.actuator(i).name for i in range(model.nu)) == HOAP3_SPEC.actuators
    for j in HOAP3_JOINTS:
        assert model.jnt_type[model.joint(j).id] == mujoco.mjtJoint.mjJNT_HINGE
        assert model.actuator(j).trnid[0] == model.joint(j).id
        model.sensor(j + "_pos"), model.sensor(j + "_vel")
    # manual names: each chain numbered 1..6 (legs, arms), BODY_JOINT[1], HEAD_JOINT[1..3]
    assert [HOAP3_JOINT_NAMES[j] for j in expected[:6]] == [f"RLEG_JOINT[{i}]" for i in range(1, 7)]
    assert [HOAP3_JOINT_NAMES[j] for j in expected[18:24]] == [f"LARM_JOINT[{i}]" for i in range(1, 7)]
    assert HOAP3_JOINT_NAMES["right_fingers"] == "RARM_JOINT[5]"
    assert HOAP3_JOINT_NAMES["right_wrist_yaw"] == "RARM_JOINT[6]"
    assert [HOAP3_JOINT_NAMES[j] for j in expected[24:]] == ["BODY_JOINT[1]"] + [f"HEAD_JOINT[{i}]" for i in (1, 2, 3)]
    # serial chains: each joint's body is a child of the previous joint's body (the hand torsion, [6], carries
    # the fingers, [5])
    arm_chain = expected[12:16] + ("right_wrist_yaw", "right_fingers")
    for chain in (expected[:6], expected[6:12], arm_chain, ("waist_pitch", "head_pan", "head_tilt")):
        bodies = [model.joint(j).bodyid[0] for j in chain]
        for parent, child in zip(bodies, bodies[1:]):
            assert model.body_parentid[child] == parent
    # head tilt then roll in one body (the massless tilt link)
    assert model.joint("head_tilt").bodyid[0] == model.joint("head_roll").bodyid[0]
    assert model.joint("head_tilt").id < model.joint("head_roll").id


def test_elements_are_named(model):
    for foot in HOAP3_SPEC.feet:
        model.body(foot.body), model.site(foot.sole_site), model.sensor(foot.contact_sensor)
        assert foot.ft_site is None and foot.force_sensor is None
        for suffix in ("_pos", "_xaxis", "_zaxis"):
            model.sensor(foot.sole_site + suffix)
    for name in ("imu_acc", "imu_gyro", "imu_quat", "pelvis_pos", "pelvis_quat", "pelvis_linvel", "com",
                 "com_vel", "angmom", "pelvis_floor_contact", "upper_body_floor_contact"):
        model.sensor(name)
    for side in SIDES:
        for part in ("thigh", "shank"):
            model.sensor(f"{side}_{part}_floor_contact")
        for name in HOAP3_FSR_SENSORS[side]:
            assert model.sensor(name).type[0] == mujoco.mjtSensor.mjSENS_TOUCH
            model.site(name), model.geom(name + "_pad")
    for cam in ("tracking", "side", "front"):
        model.camera(cam)
    assert model.body(model.site("imu").bodyid[0]).name == "chest"
    model.key("home"), model.joint("root"), model.geom("floor")
    assert model.jnt_type[model.joint("root").id] == mujoco.mjtJoint.mjJNT_FREE
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_options_and_bad_inputs(model):
    assert TORSO_OPTIONS == ("full", "rigid", "emulator")
    assert build_hoap3_model() is model  # cached
    for actuation in ACTUATION_OPTIONS:
        assert build_hoap3_model("full", actuation).nu == 28
    with pytest.raises(ValueError, match=r"torso='arms'.*'full', 'rigid', 'emulator'"):
        build_hoap3_model("arms")
    with pytest.raises(ValueError, match=r"actuation='velocity'.*'torque'.*'position'"):
        build_hoap3_model("full", "velocity")
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="torque_scale"):
            build_hoap3_model("full", "torque", bad)
    with pytest.raises(TypeError, match="torque_scale"):
        build_hoap3_model("full", "torque", "2")
    with pytest.raises(ValueError, match="tail"):
        standing_qpos(model, {"tail": 0.1})
    with pytest.raises(ValueError, match="right_knee.*com_height"):
        standing_qpos(model, {"right_knee": 0.1}, com_height=0.29)
    with pytest.raises(ValueError, match="joint='tail'"):
        actuator_force_range("tail")
    with pytest.raises(ValueError, match="com_height=0.35.*reach"):
        stance_for_com_height(model, 0.35)
    with pytest.raises(ValueError, match="side='middle'"):
        fsr_positions("middle")


# --------------------------------------------------------------------------------------------------------------
# mass sheet
# --------------------------------------------------------------------------------------------------------------


def test_total_and_group_masses(model):
    pelvis = model.body("pelvis").id
    assert model.body_subtreemass[pelvis] == pytest.approx(PUB["mass"], abs=0.005)
    assert model.body_subtreemass[pelvis] == pytest.approx(8.8024, abs=1e-9)  # sheet sum
    for side in SIDES:
        assert model.body_subtreemass[model.body(f"{side}_hip_yaw_link").id] == pytest.approx(1.4647)
        assert model.body_subtreemass[model.body(f"{side}_shoulder_pitch_link").id] == pytest.approx(0.8565)
        forearm = model.body_subtreemass[model.body(f"{side}_forearm").id]
        assert forearm == pytest.approx(0.216)  # forearm + hand + fingers = the sheet's elbow link
    assert model.body_subtreemass[model.body("head_pan_link").id] == pytest.approx(0.071 + 0.412)
    assert model.body("chest").mass[0] == pytest.approx(3.26)
    assert model.body("pelvis").mass[0] == pytest.approx(0.417)


def test_inertials_are_the_asset_values(model):
    """Each compiled body keeps the CoM and diagonal inertia written in the asset (no re-balancing)."""
    root = ET.parse(HOAP3_ASSET).getroot()
    checked = 0
    for body in root.iter("body"):
        inertial = body.find("inertial")
        b = model.body(body.get("name"))
        assert b.mass[0] == pytest.approx(float(inertial.get("mass")))
        np.testing.assert_allclose(b.ipos, [float(v) for v in inertial.get("pos").split()], atol=1e-12)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, b.iquat)
        rot = rot.reshape(3, 3)
        tensor = rot @ np.diag(b.inertia) @ rot.T
        np.testing.assert_allclose(tensor, np.diag([float(v) for v in inertial.get("diaginertia").split()]),
                                   atol=1e-12)
        checked += 1
    assert checked == model.nbody - 1


def test_chest_com_in_the_waist_frame(model):
    """The sheet's chest CoM (-49.5, 0.9, +84.2) mm from the waist joint: inside the chest, above the joint."""
    d = zero_pose(model)
    com = d.xipos[model.body("chest").id] - d.site("pelvis").xpos
    np.testing.assert_allclose(com, [-0.0495, 0.0009, 0.0842], atol=1e-12)


def test_arm_mass_sheet_in_the_manuals_arm_forward_pose(model):
    """With the shoulder pitch at the manual's zero (model -90 deg) the arm links' CoMs are the sheet's values."""
    d = mujoco.MjData(model)
    d.qpos[:] = model.qpos0
    d.qpos[model.joint("right_shoulder_pitch").qposadr[0]] = -math.pi / 2
    mujoco.mj_kinematics(model, d)
    mujoco.mj_comPos(model, d)
    shoulder = d.xpos[model.body("right_shoulder_pitch_link").id]
    elbow = d.xpos[model.body("right_forearm").id]
    np.testing.assert_allclose(elbow - shoulder, [PUB["upper_arm"], 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(d.xipos[model.body("right_upper_arm").id] - shoulder, [0.0464, -0.0007, -0.0038],
                               atol=1e-12)
    np.testing.assert_allclose(d.xipos[model.body("right_shoulder_pitch_link").id] - shoulder,
                               [0.0001, 0.0063, -0.0067], atol=1e-12)
    np.testing.assert_allclose(d.subtree_com[model.body("right_forearm").id] - elbow, [0.0664, -0.0006, 0.0010],
                               atol=1e-12)


def test_straight_leg_com_height(model):
    d = zero_pose(model)
    com = d.subtree_com[model.body("pelvis").id]
    assert com[2] == pytest.approx(PUB["com_height"], abs=5e-4)  # 0.30200 m
    assert com[0] == pytest.approx(-0.038, abs=1e-3) and abs(com[1]) < 1e-3


# --------------------------------------------------------------------------------------------------------------
# geometry (zero pose)
# --------------------------------------------------------------------------------------------------------------


def test_lengths(model):
    d = zero_pose(model)
    waist = d.site("pelvis").xpos

    def pos(name):
        return d.xpos[model.body(name).id]

    for side, sign in (("right", -1.0), ("left", 1.0)):
        hip, knee, ankle = pos(f"{side}_thigh"), pos(f"{side}_shank"), pos(f"{side}_ankle_pitch_link")
        np.testing.assert_allclose(pos(f"{side}_hip_yaw_link"), hip)
        np.testing.assert_allclose(pos(f"{side}_hip_roll_link"), hip)
        np.testing.assert_allclose(pos(f"{side}_foot"), ankle)
        np.testing.assert_allclose(hip - waist, [PUB["hip_x"], sign * 0.5 * PUB["hip_spacing"], -PUB["waist_to_hip"]])
        assert np.linalg.norm(hip - knee) == pytest.approx(PUB["thigh"]) == pytest.approx(0.105)
        assert np.linalg.norm(knee - ankle) == pytest.approx(PUB["shank"]) == pytest.approx(0.105)
        assert ankle[2] - d.site(f"{side}_sole").xpos[2] == pytest.approx(PUB["ankle_height"]) == pytest.approx(0.04)
        assert d.site(f"{side}_sole").xpos[2] == pytest.approx(0.0, abs=1e-12)
    assert pos("left_thigh")[1] - pos("right_thigh")[1] == pytest.approx(0.078)
    shoulders = pos("left_shoulder_pitch_link") - pos("right_shoulder_pitch_link")
    assert shoulders[1] == pytest.approx(PUB["shoulder_spacing"])
    assert pos("right_shoulder_pitch_link")[2] - waist[2] == pytest.approx(PUB["waist_to_shoulder"])
    assert pos("head")[2] - pos("head_pan_link")[2] == pytest.approx(PUB["neck"])
    assert waist[2] == pytest.approx(PUB["pelvis_height"])
    # arms hang: the elbow straight below the shoulder
    elbow = pos("right_forearm") - pos("right_shoulder_pitch_link")
    np.testing.assert_allclose(elbow, [0.0, 0.0, -PUB["upper_arm"]], atol=1e-12)


def test_height(model):
    """Highest point of the robot (any geom's bounding box) about 0.60 m above the floor."""
    d = zero_pose(model)
    top = -np.inf
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0:
            continue
        centre = d.geom_xpos[g] + d.geom_xmat[g].reshape(3, 3) @ model.geom_aabb[g, :3]
        half = np.abs(d.geom_xmat[g].reshape(3, 3)) @ model.geom_aabb[g, 3:]
        top = max(top, centre[2] + half[2])
    assert top == pytest.approx(PUB["height"], abs=1e-9)
    assert top == pytest.approx(0.60, abs=0.01)


def test_joint_ranges_are_the_manuals(model):
    for j in HOAP3_JOINTS:
        lo, hi = MANUAL_RANGES.get(j, MANUAL_RANGES.get(kind(j)))
        if kind(j) == "shoulder_pitch":
            lo, hi = lo - 90, hi - 90
        np.testing.assert_allclose(np.degrees(model.jnt_range[model.joint(j).id]), [lo, hi], atol=1e-9)
        assert model.jnt_limited[model.joint(j).id]
    for j, angle in HOAP3_SPEC.nominal_pose.items():
        lo, hi = model.jnt_range[model.joint(j).id]
        assert lo < angle < hi, j


def test_torque_limits_are_the_peak_values():
    for scale in (1.0, 0.5):
        mp = build_hoap3_model("full", "position", scale)
        mt = build_hoap3_model("full", "torque", scale)
        for j in HOAP3_JOINTS:
            limit = MANUAL_PEAK[kind(j)] * scale
            assert HOAP3_PEAK_TORQUE[kind(j)] == MANUAL_PEAK[kind(j)]
            assert actuator_force_range(j, scale) == pytest.approx(limit)
            np.testing.assert_allclose(mp.actuator(j).forcerange, [-limit, limit])
            assert mt.actuator(j).gear[0] == pytest.approx(limit)
            np.testing.assert_allclose(mt.actuator(j).ctrlrange, [-1.0, 1.0])
            assert mp.dof_armature[mp.joint(j).dofadr[0]] > 0


def test_sole_outline_and_fsr_positions(model):
    d = zero_pose(model)
    for side, out in (("right", -1.0), ("left", 1.0)):
        ankle = d.xpos[model.body(f"{side}_foot").id]
        geom = model.geom(f"{side}_sole_geom")
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_BOX and model.body(geom.bodyid[0]).name == f"{side}_foot"
        centre = d.geom_xpos[geom.id]
        half = geom.size
        np.testing.assert_allclose(2 * half[:2], [0.108, 0.073])
        assert 2 * half[2] == pytest.approx(PUB["sole_thickness"])
        assert ankle[0] - (centre[0] - half[0]) == pytest.approx(0.040)  # heel
        assert (centre[0] + half[0]) - ankle[0] == pytest.approx(0.068)  # toe
        assert out * (centre[1] - ankle[1]) + half[1] == pytest.approx(0.0415)  # outer edge
        assert half[1] - out * (centre[1] - ankle[1]) == pytest.approx(0.0315)  # inner edge
        assert centre[2] - half[2] == pytest.approx(0.001)  # 1 mm above the sole plane (the pads protrude)
        sole = d.site(f"{side}_sole").xpos
        np.testing.assert_allclose(sole[:2], centre[:2], atol=1e-12)  # the sole site at the outline's centre
        # FSRs (driver geometry): 55.5 mm ahead / 27.5 mm behind, 28.5 mm outward / 18.5 mm inward of the ankle
        expected = {
            "front_outer": (0.0555, out * 0.0285), "front_inner": (0.0555, -out * 0.0185),
            "back_outer": (-0.0275, out * 0.0285), "back_inner": (-0.0275, -out * 0.0185),
        }
        points = fsr_positions(side)
        for name, point in zip(HOAP3_FSR_SENSORS[side], points):
            x, y = expected[name.split("_fsr_")[1]]
            np.testing.assert_allclose(point, [x, y, -0.040], atol=1e-12)
            pad = model.geom(name + "_pad")
            pad_bottom = d.geom_xpos[pad.id] - [0.0, 0.0, pad.size[0]]
            np.testing.assert_allclose(pad_bottom - ankle, point, atol=1e-12)  # the pad touches the sole plane
            np.testing.assert_allclose(d.site(name).xpos[:2] - ankle[:2], point[:2], atol=1e-12)


def test_collision_filter(model):
    """Legs hit the floor and each other; the upper body and pelvis hit the floor only; visual geoms nothing."""
    floor = model.geom("floor").id

    def collide(a, b):
        return bool(model.geom_contype[a] & model.geom_conaffinity[b]) or bool(
            model.geom_contype[b] & model.geom_conaffinity[a])

    legs = {model.body(f"{s}_{b}").id for s in SIDES for b in ("thigh", "shank", "foot")}
    colliding = [g for g in range(model.ngeom) if g != floor and (model.geom_contype[g] or model.geom_conaffinity[g])]
    for g in colliding:
        assert collide(g, floor)
        for h in colliding:
            if model.geom_bodyid[g] != model.geom_bodyid[h]:
                assert collide(g, h) == (model.geom_bodyid[g] in legs and model.geom_bodyid[h] in legs)
    visual = [g for g in range(model.ngeom) if model.geom_group[g] == 2]
    assert len(visual) > 30
    assert all(model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0 for g in visual)
    # nothing touches at the zero pose except the pads on the floor
    d = zero_pose(model)
    mujoco.mj_collision(model, d)
    pads = {model.geom(n + "_pad").id for s in SIDES for n in HOAP3_FSR_SENSORS[s]}
    assert {c.geom2 for c in d.contact[: d.ncon]} <= pads


# --------------------------------------------------------------------------------------------------------------
# stances and CoM heights
# --------------------------------------------------------------------------------------------------------------


def test_home_is_the_nominal_stance(model):
    d = home(model)
    for foot in HOAP3_SPEC.feet:
        sole = d.site(foot.sole_site)
        assert sole.xpos[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(sole.xmat.reshape(3, 3), np.eye(3), atol=1e-12)  # flat
    for j, angle in HOAP3_SPEC.nominal_pose.items():
        assert d.joint(j).qpos[0] == pytest.approx(angle)
        lo, hi = model.jnt_range[model.joint(j).id]
        assert 0.5 * (lo + hi) + 0.5 * (hi - lo) * d.ctrl[model.actuator(j).id] == pytest.approx(angle)
    com = d.subtree_com[model.body("pelvis").id]
    soles = np.mean([d.site(f.sole_site).xpos for f in HOAP3_SPEC.feet], axis=0)
    assert com[2] == pytest.approx(NOMINAL_COM_HEIGHT, abs=1e-6)
    assert com[0] == pytest.approx(soles[0], abs=1e-6)  # centred over the soles
    # the stored stance is the solver's
    np.testing.assert_allclose(standing_qpos(model, com_height=NOMINAL_COM_HEIGHT), d.qpos, atol=1e-6)
    h, dx = stance_for_com_height(model, NOMINAL_COM_HEIGHT)
    assert d.qpos[2] == pytest.approx(h, abs=1e-6)
    nominal = leg_pose(h, dx)
    for j, angle in nominal.items():
        assert HOAP3_SPEC.nominal_pose[j] == pytest.approx(angle, abs=1e-6)
    assert math.degrees(nominal["right_knee"]) > 30.0  # knees bent for walking
    # with the waist bent forward the legs move the pelvis back over the soles to keep the CoM centred
    upright_offset = soles[0] - d.qpos[0]
    d.qpos[:] = standing_qpos(model, {"waist_pitch": 0.3}, com_height=NOMINAL_COM_HEIGHT)
    mujoco.mj_forward(model, d)
    com = d.subtree_com[model.body("pelvis").id]
    soles = np.mean([d.site(f.sole_site).xpos for f in HOAP3_SPEC.feet], axis=0)
    assert com[2] == pytest.approx(NOMINAL_COM_HEIGHT, abs=1e-6) and com[0] == pytest.approx(soles[0], abs=1e-6)
    assert soles[0] - d.qpos[0] > upright_offset + 0.005


def test_com_heights_reachable_with_bent_knees(model):
    """The straight-leg CoM is 0.302 m; the thesis's 0.32 m CoG height is out of reach, and bending the knees
    lowers the highest reachable CoM monotonically (knee exactly at the bound there)."""
    straight = max_com_height(model, 0.0)
    # centring the CoM over the soles tilts the straight legs forward: 0.3010 m < 0.3020 m of the zero pose
    assert 0.30 < straight < PUB["com_height"] < PUB["walk_com_height"]
    with pytest.raises(ValueError, match="reach"):
        stance_for_com_height(model, PUB["walk_com_height"])
    previous = straight
    for knee_deg in (10.0, 20.0, 30.0):
        z = max_com_height(model, math.radians(knee_deg))
        assert z < previous
        h, dx = stance_for_com_height(model, z)
        assert math.degrees(leg_pose(h, dx)["right_knee"]) == pytest.approx(knee_deg, abs=1e-3)
        previous = z
    assert previous == pytest.approx(0.2952, abs=5e-4)  # knee >= 30 deg


# --------------------------------------------------------------------------------------------------------------
# standing under the servos; FSR ZMP
# --------------------------------------------------------------------------------------------------------------


def _contact_zmp(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """Net ZMP of both feet from the floor-contact sensors (wrench about the force-weighted contact point)."""
    rows = np.array([d.sensor(f.contact_sensor).data for f in HOAP3_SPEC.feet])
    cops, valid = zmp_from_wrench(rows[:, 7:10], rows[:, 1:4], rows[:, 4:7], 1.0)
    zmp, ok = combine_cops(cops[None], rows[None, :, 3], valid[None], 1.0)
    assert ok[0]
    return zmp[0]


def _support_margin(m: mujoco.MjModel, d: mujoco.MjData, point: np.ndarray) -> float:
    """Signed distance of ``point`` to the convex hull of the FSR rectangles of both soles (inside > 0)."""
    corners = []
    for side in SIDES:
        pts = np.array([d.site(n).xpos[:2] for n in HOAP3_FSR_SENSORS[side]])
        corners.append(pts)
    verts, count = support_polygon(np.array(corners)[None], np.ones((1, 2), bool))
    return float(signed_distance_to_polygon(point[None], verts, count)[0])


def test_stands_five_seconds_under_position_servos(model):
    d = home(model)
    z0 = d.qpos[2]
    fall = [model.sensor(n).id for n in ("pelvis_floor_contact", "upper_body_floor_contact")] + [
        model.sensor(f"{s}_{p}_floor_contact").id for s in SIDES for p in ("thigh", "shank")]
    worst_margin = np.inf
    for step in range(round(5.0 / model.opt.timestep)):
        mujoco.mj_step(model, d)
        if step % 10 == 0:
            assert abs(d.qpos[2] - z0) < 0.005
            assert all(d.sensor(s).data[0] == 0 for s in fall)
            if step > 0:
                zmp, ok = fsr_zmp(model, d)
                assert ok
                worst_margin = min(worst_margin, _support_margin(model, d, _contact_zmp(model, d)))
    assert worst_margin > 0.01  # the ZMP stays > 1 cm inside the FSR support polygon
    imu = np.zeros(9)
    mujoco.mju_quat2Mat(imu, d.sensor("imu_quat").data)
    imu = imu.reshape(3, 3)
    assert imu[2, 2] > math.cos(math.radians(1.0))  # the chest stays upright
    assert np.abs(d.qvel).max() < 1e-3  # at rest
    # at rest the posture sensor reads gravity's reaction, +g up, in its own (chest) frame
    np.testing.assert_allclose(d.sensor("imu_acc").data, imu.T @ [0.0, 0.0, G], atol=0.01)
    assert d.ncon == 8  # standing on the eight FSR pads
    for j, angle in HOAP3_SPEC.nominal_pose.items():
        assert d.joint(j).qpos[0] == pytest.approx(angle, abs=math.radians(0.6)), j
    # the sole sensors: flat, on the floor
    for foot in HOAP3_SPEC.feet:
        np.testing.assert_allclose(d.sensor(foot.sole_site + "_zaxis").data, [0, 0, 1], atol=3e-3)
        assert abs(d.sensor(foot.sole_site + "_pos").data[2]) < 1e-3
    total = sum(d.sensor(n).data[0] for s in SIDES for n in HOAP3_FSR_SENSORS[s])
    assert total == pytest.approx(model.body_subtreemass[1] * G, rel=1e-3)  # the FSRs carry the whole weight


def test_fsr_zmp_equals_contact_zmp(model):
    """In stance and while a horizontal push on the chest moves the ZMP, sum f_i p_i / sum f_i over the 8 FSRs
    matches the ZMP of the floor-contact wrenches within 1 mm, as long as only the pads touch the floor."""
    d = home(model)
    chest = model.body("chest").id
    pads = {model.geom(n + "_pad").id for s in SIDES for n in HOAP3_FSR_SENSORS[s]}
    shifts = []
    for step in range(1500):
        t = step * model.opt.timestep
        d.xfrc_applied[chest, :2] = (4.0, -2.0) if 1.0 <= t < 1.3 else (0.0, 0.0)
        mujoco.mj_step(model, d)
        assert {c.geom2 for c in d.contact[: d.ncon]} <= pads
        if step % 10 == 0 and step > 0:
            zmp, ok = fsr_zmp(model, d)
            assert ok
            ref = _contact_zmp(model, d)
            np.testing.assert_allclose(zmp, ref, atol=1e-3)
            shifts.append(ref)
    shifts = np.array(shifts)
    assert np.ptp(shifts[:, 0]) > 0.01 and np.ptp(shifts[:, 1]) > 0.005  # the push really moved the ZMP

