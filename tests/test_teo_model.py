"""TEO model (assets/teo.xml + biped_envs.robots.teo) against its data sheet, docs/sources.md#teo-repositories."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from biped_envs.robots.teo import (
    ACTUATION_OPTIONS,
    FORCE_RANGE_FACTOR,
    TEO_ASSET,
    TEO_BODY_NAMES,
    TEO_CAN_IDS,
    TEO_DESIGN_MAX_TORQUE,
    TEO_JOINT_NAMES,
    TEO_LEG_JOINTS,
    TEO_SPEC,
    TEO_TRUNK_JOINTS,
    UPPER_BODY_OPTIONS,
    actuator_force_range,
    build_teo_model,
    joint_speed_limit,
    standing_qpos,
    upper_body_joints,
)

PUB = TEO_SPEC.published
RIGHT = TEO_SPEC.feet[0]
WHOLE_ROBOT = ("rigid", "trunk_joints", "articulated")


def zero_pose_data(model: mujoco.MjModel) -> mujoco.MjData:
    """Robot in the zero pose with the pelvis at the published height, kinematics only."""
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[:7] = (0.0, 0.0, PUB["pelvis_height"], 1.0, 0.0, 0.0, 0.0)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return data


def body_pos(data: mujoco.MjData, name: str) -> np.ndarray:
    return data.body(name).xpos.copy()


# --------------------------------------------------------------------------------------------------------------
# names, variants
# --------------------------------------------------------------------------------------------------------------


def test_spec_names_and_order():
    kinds = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
    assert TEO_SPEC.joints == tuple(f"{s}_{k}" for s in ("right", "left") for k in kinds)
    assert TEO_SPEC.actuators == TEO_SPEC.joints
    assert TEO_JOINT_NAMES["right_hip_yaw"] == "AxialRightHip"
    assert TEO_JOINT_NAMES["right_hip_roll"] == "SagittalRightHip"
    assert TEO_JOINT_NAMES["right_hip_pitch"] == "FrontalRightHip"
    assert TEO_JOINT_NAMES["right_knee"] == "FrontalRightKnee"
    assert TEO_JOINT_NAMES["right_ankle_pitch"] == "FrontalRightAnkle"
    assert TEO_JOINT_NAMES["left_ankle_roll"] == "SagittalLeftAnkle"
    assert sorted(TEO_CAN_IDS[j] for j in TEO_LEG_JOINTS) == list(range(1, 13))
    assert [f.body for f in TEO_SPEC.feet] == ["right_foot", "left_foot"]


@pytest.mark.parametrize("upper_body", UPPER_BODY_OPTIONS)
@pytest.mark.parametrize("actuation", ACTUATION_OPTIONS)
def test_every_element_is_named(upper_body, actuation):
    m = build_teo_model(upper_body, actuation)
    for obj, count in (
        (mujoco.mjtObj.mjOBJ_BODY, m.nbody),
        (mujoco.mjtObj.mjOBJ_JOINT, m.njnt),
        (mujoco.mjtObj.mjOBJ_SITE, m.nsite),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu),
        (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor),
    ):
        for i in range(1 if obj == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(m, obj, i), (obj, i)
    for j in TEO_SPEC.joints:
        m.joint(j), m.actuator(j), m.sensor(j + "_pos"), m.sensor(j + "_vel")
    for foot in TEO_SPEC.feet:
        m.body(foot.body), m.site(foot.sole_site), m.site(foot.ft_site)
        m.sensor(foot.force_sensor), m.sensor(foot.torque_sensor), m.sensor(foot.contact_sensor)
    for name in ("imu_acc", "imu_gyro", "imu_quat", "pelvis_pos", "pelvis_quat", "pelvis_linvel", "com",
                 "com_vel", "angmom"):
        m.sensor(name)
    m.site("pelvis"), m.site("imu"), m.geom("floor"), m.joint("root"), m.key("home")
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.timestep == pytest.approx(0.002)


def test_upper_body_variants():
    rigid, trunk, bare = (build_teo_model(u) for u in ("rigid", "trunk_joints", "none"))
    assert rigid.nu == bare.nu == 12 and trunk.nu == 14
    assert rigid.nq == bare.nq == 19 and trunk.nq == 21
    for j in TEO_TRUNK_JOINTS:
        assert trunk.joint(j) and trunk.actuator(j)
        assert mujoco.mj_name2id(rigid, mujoco.mjtObj.mjOBJ_JOINT, j) == -1
    # trunk yaw then pitch, axes z then y
    assert trunk.body(trunk.joint("trunk_pitch").bodyid[0]).parentid[0] == trunk.joint("trunk_yaw").bodyid[0]
    np.testing.assert_allclose(trunk.jnt_axis[trunk.joint("trunk_yaw").id], [0, 0, 1])
    np.testing.assert_allclose(trunk.jnt_axis[trunk.joint("trunk_pitch").id], [0, 1, 0])
    # IMU on the torso, or on the pelvis without an upper body
    assert rigid.body(rigid.site("imu").bodyid[0]).name == "torso"
    assert bare.body(bare.site("imu").bodyid[0]).name == "pelvis"
    assert mujoco.mj_name2id(bare, mujoco.mjtObj.mjOBJ_BODY, "torso") == -1
    assert build_teo_model("rigid") is rigid  # cached


def test_bad_inputs():
    with pytest.raises(ValueError, match=r"upper_body='arms'.*'rigid'.*'trunk_joints'.*'none'"):
        build_teo_model("arms")
    with pytest.raises(ValueError, match=r"actuation='velocity'.*'torque'.*'position'"):
        build_teo_model("rigid", "velocity")
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="torque_scale"):
            build_teo_model("rigid", "torque", bad)
    with pytest.raises(TypeError, match="torque_scale"):
        build_teo_model("rigid", "torque", "2")
    with pytest.raises(ValueError, match="elbow"):
        standing_qpos(build_teo_model(), {"elbow": 0.1})


# --------------------------------------------------------------------------------------------------------------
# mass, inertia, CoM
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("upper_body", WHOLE_ROBOT)
def test_total_mass(upper_body):
    m = build_teo_model(upper_body)
    assert m.body_subtreemass[0] == pytest.approx(PUB["mass"], rel=0.01)
    assert m.body_subtreemass[m.body("pelvis").id] == pytest.approx(PUB["mass"], rel=1e-6)


def test_lower_body_mass():
    bare = build_teo_model("none")
    rigid = build_teo_model("rigid")
    legs = [n for n in TEO_BODY_NAMES if n.startswith(("right_", "left_"))] + ["right_foot", "left_foot", "pelvis"]
    expected = sum(rigid.body(n).mass[0] for n in legs)
    assert bare.body_subtreemass[0] == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(PUB["lower_body_mass"], rel=1e-6)


def _tensor(body) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, body.iquat)
    rot = rot.reshape(3, 3)
    return rot @ np.diag(body.inertia) @ rot.T


def test_inertias_are_the_published_full_tensors():
    """Each compiled body keeps the CoM and the full tensor written in the asset (no balancing, no loss)."""
    m = build_teo_model("trunk_joints")
    root = ET.parse(TEO_ASSET).getroot()
    checked = 0
    for body in root.iter("body"):
        inertial = body.find("inertial")
        if inertial is None:
            continue
        b = m.body(body.get("name"))
        assert b.mass[0] == pytest.approx(float(inertial.get("mass")))
        np.testing.assert_allclose(b.ipos, [float(v) for v in inertial.get("pos").split()], atol=1e-12)
        ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in inertial.get("fullinertia").split())
        full = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        np.testing.assert_allclose(_tensor(b), full, atol=1e-9 * np.abs(full).max())
        checked += 1
    assert checked == m.nbody - 1 - 2  # every body but the world and the two massless sole plates


@pytest.mark.parametrize("upper_body", WHOLE_ROBOT)
def test_com_height(upper_body):
    m = build_teo_model(upper_body)
    d = zero_pose_data(m)
    com = d.subtree_com[m.body("pelvis").id]
    assert com[2] == pytest.approx(PUB["com_height"], abs=0.01)
    assert abs(com[0]) < 0.02 and abs(com[1]) < 0.01


# --------------------------------------------------------------------------------------------------------------
# lengths and geometry (zero pose)
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("upper_body", UPPER_BODY_OPTIONS)
def test_zero_pose_lengths(upper_body):
    m = build_teo_model(upper_body)
    d = zero_pose_data(m)
    pelvis = d.site("pelvis").xpos
    assert pelvis[2] == pytest.approx(PUB["pelvis_height"], abs=1e-12)
    for foot in TEO_SPEC.feet:
        assert d.site(foot.sole_site).xpos[2] == pytest.approx(0.0, abs=1e-12)  # soles on the floor
    for side, sign in (("right", -1.0), ("left", 1.0)):
        yaw = body_pos(d, f"{side}_hip_yaw_link")
        hip = body_pos(d, f"{side}_thigh")
        knee = body_pos(d, f"{side}_shank")
        ankle = body_pos(d, f"{side}_ankle_pitch_link")
        assert np.allclose(body_pos(d, f"{side}_hip_roll_link"), hip)
        assert np.allclose(body_pos(d, f"{side}_ankle_roll_link"), ankle)
        assert yaw[2] == pytest.approx(pelvis[2])
        assert yaw[2] - hip[2] == pytest.approx(PUB["hip_yaw_to_roll"])
        assert np.linalg.norm(hip - knee) == pytest.approx(PUB["thigh"])
        assert knee[2] - ankle[2] == pytest.approx(PUB["shank"])
        # the ankle is 17.5 mm closer to the mid-line than the hip
        assert sign * (knee[1] - ankle[1]) == pytest.approx(PUB["shank_jog"])
        assert ankle[2] - d.site(f"{side}_sole").xpos[2] == pytest.approx(PUB["ankle_height"])
        assert sign * hip[1] == pytest.approx(0.5 * PUB["hip_spacing"])
    hip_r, hip_l = body_pos(d, "right_thigh"), body_pos(d, "left_thigh")
    ank_r, ank_l = body_pos(d, "right_ankle_pitch_link"), body_pos(d, "left_ankle_pitch_link")
    assert hip_l[1] - hip_r[1] == pytest.approx(PUB["hip_spacing"])
    assert ank_l[1] - ank_r[1] == pytest.approx(PUB["ankle_spacing"])


def test_sole_geometry():
    m = build_teo_model()
    d = zero_pose_data(m)
    for foot in TEO_SPEC.feet:
        side = foot.body.split("_")[0]
        geom = m.geom(f"{side}_sole_geom")
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_BOX
        assert m.body(geom.bodyid[0]).name == foot.body
        np.testing.assert_allclose(geom.size[:2], [0.5 * foot.length, 0.5 * foot.width])
        assert (foot.length, foot.width) == (PUB["sole_length"], PUB["sole_width"])
        box_bottom = d.geom(geom.id).xpos[2] - geom.size[2]
        sole = d.site(foot.sole_site).xpos
        ankle = body_pos(d, f"{side}_ankle_roll_link")
        assert box_bottom == pytest.approx(sole[2], abs=1e-12)
        np.testing.assert_allclose(d.geom(geom.id).xpos[:2], sole[:2], atol=1e-12)  # site at the sole centre
        heel = sole[0] - 0.5 * foot.length
        assert ankle[0] - heel == pytest.approx(foot.ankle_to_heel)
        assert ankle[2] - sole[2] == pytest.approx(foot.ankle_height)
        ft = d.site(foot.ft_site).xpos
        assert ft[2] - sole[2] == pytest.approx(foot.ft_height)
        assert m.body(m.site(foot.ft_site).bodyid[0]).name == foot.body
        assert m.body(foot.body).mass[0] == 0.0  # massless sole plate below the JR3


# --------------------------------------------------------------------------------------------------------------
# joints: axes, signs, limits, actuators
# --------------------------------------------------------------------------------------------------------------

AXES = {"hip_yaw": 2, "hip_roll": 0, "hip_pitch": 1, "knee": 1, "ankle_pitch": 1, "ankle_roll": 0}


def test_joint_axes_same_on_both_legs():
    m = build_teo_model()
    for j in TEO_SPEC.joints:
        kind = j.split("_", 1)[1]
        np.testing.assert_array_equal(m.jnt_axis[m.joint(j).id], np.eye(3)[AXES[kind]])
        assert m.jnt_limited[m.joint(j).id]


def _moved(m, joint: str, angle: float) -> mujoco.MjData:
    d = zero_pose_data(m)
    d.qpos[m.joint(joint).qposadr[0]] = angle
    mujoco.mj_kinematics(m, d)
    return d


@pytest.mark.parametrize("side", ["right", "left"])
def test_sign_conventions(side):
    m = build_teo_model()
    d0 = zero_pose_data(m)
    a = 0.2

    def toe(d):
        return d.site(f"{side}_sole").xpos + d.site(f"{side}_sole").xmat.reshape(3, 3) @ [0.1, 0, 0]

    # knee + = flexion: the ankle moves backward and up relative to the hip
    d = _moved(m, f"{side}_knee", a)
    rel0 = body_pos(d0, f"{side}_ankle_pitch_link") - body_pos(d0, f"{side}_thigh")
    rel = body_pos(d, f"{side}_ankle_pitch_link") - body_pos(d, f"{side}_thigh")
    assert rel[0] < rel0[0] - 0.01 and rel[2] > rel0[2] + 0.001
    # hip pitch + = the leg swings backward
    d = _moved(m, f"{side}_hip_pitch", a)
    assert body_pos(d, f"{side}_shank")[0] < -0.05
    # ankle pitch + = toes down
    d = _moved(m, f"{side}_ankle_pitch", a)
    assert toe(d)[2] < toe(d0)[2] - 0.01
    # hip roll +: rotation about +x moves the foot towards +y (both legs)
    d = _moved(m, f"{side}_hip_roll", a)
    assert d.site(f"{side}_sole").xpos[1] > d0.site(f"{side}_sole").xpos[1] + 0.05
    # hip yaw +: the toes turn towards +y
    d = _moved(m, f"{side}_hip_yaw", a)
    assert toe(d)[1] > toe(d0)[1] + 0.01


def test_soft_limits_in_degrees():
    m = build_teo_model()
    deg = {j: tuple(np.degrees(m.jnt_range[m.joint(j).id])) for j in TEO_SPEC.joints}
    assert deg["right_knee"] == pytest.approx((-61.3, 82.4))
    assert deg["right_hip_yaw"] == pytest.approx((-32.8, 27.9))
    assert deg["left_hip_yaw"] == pytest.approx((-27.9, 32.8))
    assert deg["left_ankle_roll"] == pytest.approx((-42.5, 19.9))
    for j, angle in TEO_SPEC.nominal_pose.items():
        lo, hi = m.jnt_range[m.joint(j).id]
        assert lo < angle < hi


def test_actuator_limits_and_scale():
    for scale in (1.0, 0.5):
        mp = build_teo_model("rigid", "position", scale)
        mt = build_teo_model("rigid", "torque", scale)
        for j in TEO_SPEC.joints:
            limit = FORCE_RANGE_FACTOR * TEO_DESIGN_MAX_TORQUE[j.split("_", 1)[1]] * scale
            assert actuator_force_range(j, scale) == pytest.approx(limit)
            np.testing.assert_allclose(mp.actuator(j).forcerange, [-limit, limit])
            assert mt.actuator(j).gear[0] == pytest.approx(limit)
            np.testing.assert_allclose(mt.actuator(j).ctrlrange, [-1, 1])
            assert mp.dof_armature[mp.joint(j).dofadr[0]] > 0


def test_collision_filter():
    """Legs hit the floor and each other; trunk, arms, head and pelvis hit the floor only."""
    m = build_teo_model("trunk_joints")
    floor = m.geom("floor").id

    def collide(a, b):
        return bool(m.geom_contype[a] & m.geom_conaffinity[b]) or bool(m.geom_contype[b] & m.geom_conaffinity[a])

    colliding = [g for g in range(m.ngeom) if g != floor and (m.geom_contype[g] or m.geom_conaffinity[g])]
    legs = {m.geom(n).id for n in ("right_sole_geom", "left_sole_geom", "right_shank_collision",
                                     "left_shank_collision", "right_thigh_collision", "left_thigh_collision")}
    for n in ("pelvis_collision", "torso_collision", "head_collision", "right_forearm_collision"):
        assert m.geom(n).id in colliding
    for g in colliding:
        assert collide(g, floor)
        for h in colliding:
            if g != h:
                assert collide(g, h) == (g in legs and h in legs)
    assert m.geom_friction[m.geom("right_sole_geom").id][0] == pytest.approx(1.0)


# --------------------------------------------------------------------------------------------------------------
# standing
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("upper_body", UPPER_BODY_OPTIONS)
def test_home_key_puts_soles_on_floor(upper_body):
    m = build_teo_model(upper_body)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    for foot in TEO_SPEC.feet:
        sole = d.site(foot.sole_site)
        assert sole.xpos[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(sole.xmat.reshape(3, 3), np.eye(3), atol=1e-12)  # flat foot
    for j, angle in TEO_SPEC.nominal_pose.items():
        assert d.joint(j).qpos[0] == pytest.approx(angle)
        # servo target (normalized ctrl mapped onto the joint range) is the nominal angle
        lo, hi = m.jnt_range[m.joint(j).id]
        assert 0.5 * (lo + hi) + 0.5 * (hi - lo) * d.ctrl[m.actuator(j).id] == pytest.approx(angle)
    # pelvis above the feet: the CoM projects inside both soles' span
    com = d.subtree_com[m.body("pelvis").id]
    heel = d.site(RIGHT.sole_site).xpos[0] - 0.5 * RIGHT.length
    assert heel < com[0] < heel + RIGHT.length
    # zero pose: the pelvis at the published height
    zero = standing_qpos(m, {j: 0.0 for j in TEO_SPEC.joints})
    assert zero[2] == pytest.approx(PUB["pelvis_height"], abs=1e-12)


def _settle(m: mujoco.MjModel, seconds: float) -> tuple[mujoco.MjData, np.ndarray]:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    heights = []
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
        heights.append(d.sensor("pelvis_pos").data[2])
    return d, np.array(heights)


@pytest.mark.parametrize("upper_body", UPPER_BODY_OPTIONS)
def test_position_servos_hold_nominal_stance(upper_body):
    m = build_teo_model(upper_body, "position")
    z0 = m.key("home").qpos[2]
    d, heights = _settle(m, 2.0)
    assert np.all(np.abs(heights - z0) < 0.02)
    up = np.zeros(9)
    mujoco.mju_quat2Mat(up, d.sensor("pelvis_quat").data)
    assert up.reshape(3, 3)[2, 2] > math.cos(math.radians(2.0))  # pelvis stays upright
    assert np.abs(d.qvel).max() < 1e-2  # at rest
    # standing on the four corners of each sole, nothing else touches
    assert d.ncon == 8
    feet = {m.body(f.body).id for f in TEO_SPEC.feet}
    for c in d.contact[: d.ncon]:
        assert {m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]} - {0} <= feet
    for j, angle in TEO_SPEC.nominal_pose.items():
        assert d.joint(j).qpos[0] == pytest.approx(angle, abs=math.radians(1.0))


def test_ft_and_contact_sensors_agree_in_static_stance():
    m = build_teo_model("rigid", "position")
    d, _ = _settle(m, 1.0)
    total = 0.0
    for foot in TEO_SPEC.feet:
        contact = d.sensor(foot.contact_sensor).data  # found, force(3, world, on the foot), torque(3), pos(3)
        assert contact[0] > 0
        fz_contact = contact[3]
        rot = d.site(foot.ft_site).xmat.reshape(3, 3)
        # the F/T reads the ankle's push on the (massless) sole plate = minus the ground reaction
        f_ground = -rot @ d.sensor(foot.force_sensor).data
        assert fz_contact > 0.3 * PUB["mass"] * 9.81
        assert f_ground[2] == pytest.approx(fz_contact, rel=0.01)
        np.testing.assert_allclose(f_ground, contact[1:4], atol=0.01 * fz_contact)
        # torques: the ground wrench about the F/T point from both sensors
        tau_ft = -rot @ d.sensor(foot.torque_sensor).data
        tau_contact = contact[4:7] + np.cross(contact[7:10] - d.site(foot.ft_site).xpos, contact[1:4])
        np.testing.assert_allclose(tau_ft, tau_contact, atol=0.01 * fz_contact * foot.length)
        total += fz_contact
    assert total == pytest.approx(PUB["mass"] * -m.opt.gravity[2], rel=1e-3)


def test_articulated_upper_body_is_teos_28_joints():
    """upper_body="articulated" adds both 6-joint arms and the neck (docs/sources.md#teo-upper-body): TEO's 28
    joints, each at its link's frame origin with the CF soft limits, EST torques 1.5 x continuous; the bodies and
    so the mass and zero-pose CoM are those of the arms held rigid."""
    art, trunk = build_teo_model("articulated"), build_teo_model("trunk_joints")
    joints = TEO_LEG_JOINTS + upper_body_joints("articulated")
    assert art.njnt - 1 == len(joints) == 28 and art.nu == 28
    assert [art.actuator(i).name for i in range(art.nu)] == list(joints)
    assert upper_body_joints("trunk_joints") == TEO_TRUNK_JOINTS and upper_body_joints("rigid") == ()
    names = {"right_shoulder_pitch": "FrontalRightShoulder", "left_shoulder_roll": "SagittalLeftShoulder",
             "right_shoulder_yaw": "AxialRightShoulder", "left_elbow": "FrontalLeftElbow",
             "right_wrist_yaw": "AxialRightWrist", "left_wrist_pitch": "FrontalLeftWrist",
             "neck_yaw": "AxialNeck", "neck_pitch": "FrontalNeck"}
    assert all(TEO_JOINT_NAMES[k] == v for k, v in names.items())
    limits = {"right_shoulder_pitch": (-98.1, 106.0), "left_shoulder_roll": (-23.9, 76.5),
              "right_elbow": (-99.6, 98.4), "left_wrist_yaw": (-101.3, 76.4), "neck_pitch": (-10.0, 10.0)}
    for j, deg in limits.items():
        np.testing.assert_allclose(np.degrees(art.jnt_range[art.joint(j).id]), deg, atol=1e-9)
    axes = {"right_shoulder_pitch": (0, 1, 0), "right_shoulder_roll": (1, 0, 0), "right_shoulder_yaw": (0, 0, 1),
            "right_elbow": (0, 1, 0), "neck_yaw": (0, 0, 1)}
    for j, axis in axes.items():
        np.testing.assert_allclose(art.jnt_axis[art.joint(j).id], axis)
    assert actuator_force_range("left_elbow") == pytest.approx(1.5 * 17.0)
    assert actuator_force_range("neck_yaw") == pytest.approx(1.5 * 7.0)
    assert joint_speed_limit("right_elbow") == pytest.approx(2 * math.pi * 6330 / (60 * 160))
    a, t = zero_pose_data(art), zero_pose_data(trunk)
    assert art.body_subtreemass[0] == pytest.approx(trunk.body_subtreemass[0], rel=1e-12)
    np.testing.assert_allclose(a.subtree_com[0], t.subtree_com[0], atol=1e-12)
    # the elbow l5 = 0.34692 m out and l6 = 0.32901 m below the shoulder, 0.305 m above the trunk pitch joint
    pitch = a.xanchor[art.joint("trunk_pitch").id]
    anchors = {"right_shoulder_pitch": (0.0, -0.26292, 0.305), "left_shoulder_roll": (0.0, 0.34692, 0.305),
               "right_elbow": (0.0, -0.34692, 0.305 - 0.32901), "left_wrist_yaw": (0.0, 0.34692, 0.305 - 0.54401),
               "right_wrist_pitch": (0.0, -0.34692, 0.305 - 0.54401)}
    for j, xyz in anchors.items():
        np.testing.assert_allclose(a.xanchor[art.joint(j).id] - pitch, xyz, atol=1e-9, err_msg=j)
    np.testing.assert_allclose(a.xanchor[art.joint("neck_pitch").id] - pitch, (0.0, 0.0, 0.4675), atol=1e-9)
