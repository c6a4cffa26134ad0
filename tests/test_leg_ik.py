"""Analytic leg IK (biped_envs.robots.leg_ik) on the TEO and HOAP-3 legs (their robot modules' geometries): round
trips, agreement with the MuJoCo TEO and HOAP-3 models, errors."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from biped_envs.robots import SIDES
from biped_envs.robots.hoap3 import hoap3_leg_geometry
from biped_envs.robots.leg_ik import LegGeometry, leg_fk, leg_fk_batch, leg_ik, leg_ik_batch, mirrored_leg_geometry
from biped_envs.robots.teo import TEO_SPEC, build_teo_model, teo_leg_geometry

N = 200


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    return q if np.linalg.det(q) > 0 else -q


def _leg_joints(side: str) -> list[str]:
    return [j for j in TEO_SPEC.joints if j.startswith(side + "_")]


def _sample_q(side: str, rng: np.random.Generator, n: int) -> np.ndarray:
    """Joint angles inside TEO's soft limits, knee flexed (the IK's branch)."""
    m = build_teo_model("none")
    lo, hi = m.jnt_range[[m.joint(j).id for j in _leg_joints(side)]].T
    lo = lo.copy()
    lo[3] = 0.02  # knee: flexed branch, away from the straight-knee singularity
    return rng.uniform(lo, hi, size=(n, 6))


def _pose_error(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> tuple[float, float]:
    """(max position error m, rotation error rad); ||Ra - Rb||_F = 2 sqrt(2) sin(theta/2) >= theta for small theta."""
    return float(np.abs(a[0] - b[0]).max()), float(np.linalg.norm(a[1] - b[1]))


@pytest.mark.parametrize("side", SIDES)
def test_round_trip_fk_ik_fk(side):
    geom = teo_leg_geometry(side)
    rng = np.random.default_rng(12345 + SIDES.index(side))
    qs = _sample_q(side, rng, N)
    worst_p = worst_r = worst_q = 0.0
    for q in qs:
        # an arbitrary pelvis pose in the world
        p0, r0 = rng.normal(scale=0.5, size=3), _random_rotation(rng)
        pos, rot = leg_fk(geom, q)
        foot = (p0 + r0 @ pos, r0 @ rot)
        q_ik = leg_ik(geom, (p0, r0), foot)
        back = leg_fk(geom, q_ik)
        dp, dr = _pose_error(back, (pos, rot))
        worst_p, worst_r = max(worst_p, dp), max(worst_r, dr)
        worst_q = max(worst_q, float(np.abs(q_ik - q).max()))
    assert worst_p < 1e-9
    assert worst_r < 1e-9
    assert worst_q < 1e-9  # unique solution on the branch: the same joint angles come back


@pytest.mark.parametrize("side", SIDES)
def test_batch_matches_scalar(side):
    geom = teo_leg_geometry(side)
    rng = np.random.default_rng(7)
    qs = _sample_q(side, rng, 50)
    pos, rot = leg_fk_batch(geom, qs)
    for k in range(0, 50, 7):
        p1, r1 = leg_fk(geom, qs[k])
        np.testing.assert_allclose(p1, pos[k], atol=1e-15)
        np.testing.assert_allclose(r1, rot[k], atol=1e-15)
    p0 = np.zeros((50, 3))
    r0 = np.broadcast_to(np.eye(3), (50, 3, 3))
    q_batch = leg_ik_batch(geom, (p0, r0), (pos, rot))
    np.testing.assert_allclose(q_batch, qs, atol=1e-9)
    for k in range(0, 50, 7):
        np.testing.assert_allclose(leg_ik(geom, (p0[k], r0[k]), (pos[k], rot[k])), q_batch[k], atol=1e-12)


@pytest.mark.parametrize("side", SIDES)
def test_ik_matches_mujoco_model(side):
    """leg_fk / leg_ik against the compiled MJCF: the sole site relative to the pelvis site."""
    m = build_teo_model("rigid")
    rng = np.random.default_rng(99 + SIDES.index(side))
    _check_leg_against_model(m, teo_leg_geometry(side), TEO_SPEC.feet[SIDES.index(side)].sole_site,
                             _leg_joints(side), _sample_q(side, rng, 50), rng)


def _check_leg_against_model(m, geom, sole_site, joints, qs, rng) -> None:
    """For each leg configuration of ``qs`` at a random pelvis pose: leg_fk equals the model's sole site relative
    to its pelvis site (1e-12), and leg_ik of the model's two frames gives the configuration back (1e-9)."""
    d = mujoco.MjData(m)
    adrs = [m.joint(j).qposadr[0] for j in joints]
    for q in qs:
        d.qpos[:] = m.qpos0
        d.qpos[:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        d.qpos[adrs] = q
        mujoco.mj_kinematics(m, d)
        pelvis, sole = d.site("pelvis"), d.site(sole_site)
        rp, rs = pelvis.xmat.reshape(3, 3), sole.xmat.reshape(3, 3)
        pos, rot = leg_fk(geom, q)
        np.testing.assert_allclose(pos, rp.T @ (sole.xpos - pelvis.xpos), atol=1e-12)
        np.testing.assert_allclose(rot, rp.T @ rs, atol=1e-12)
        q_ik = leg_ik(geom, (pelvis.xpos.copy(), rp), (sole.xpos.copy(), rs))
        np.testing.assert_allclose(q_ik, q, atol=1e-9)


def test_nominal_pose_foot_under_hip():
    for side, sign in zip(SIDES, (-1.0, 1.0)):
        geom = teo_leg_geometry(side)
        q = np.array([TEO_SPEC.nominal_pose[j] for j in _leg_joints(side)])
        pos, rot = leg_fk(geom, q)
        np.testing.assert_allclose(rot, np.eye(3), atol=1e-15)  # foot flat
        assert sign * pos[1] == pytest.approx(0.5 * TEO_SPEC.published["ankle_spacing"])
        np.testing.assert_allclose(leg_ik(geom, (np.zeros(3), np.eye(3)), (pos, rot)), q, atol=1e-12)


def test_teo_geometry_matches_spec():
    pub = TEO_SPEC.published
    right, left = teo_leg_geometry("right"), teo_leg_geometry("left")
    assert right.shank_jog == pytest.approx(0.5 * (pub["hip_spacing"] - pub["ankle_spacing"]))
    assert left.shank_jog == -right.shank_jog
    assert right.hip_offset[1] == -left.hip_offset[1]
    assert right.max_reach == pytest.approx(np.hypot(pub["thigh"] + pub["shank"], pub["shank_jog"]))
    with pytest.raises(ValueError, match="side='middle'"):
        teo_leg_geometry("middle")


def test_generic_geometry_without_jog():
    """A HOAP-3-like leg (no jog, hip offset in x and y, ankle-to-sole with x/y parts) round-trips too."""
    geom = LegGeometry(hip_offset=(-0.035, -0.039, -0.055), hip_yaw_to_roll=0.0, thigh=0.105, shank=0.105,
                       ankle_to_sole=(0.014, -0.005, -0.040))
    rng = np.random.default_rng(3)
    lo = np.radians([-60, -30, -60, 2, -60, -25])
    hi = np.radians([30, 20, 60, 120, 60, 25])
    qs = rng.uniform(lo, hi, size=(100, 6))
    pos, rot = leg_fk_batch(geom, qs)
    q_ik = leg_ik_batch(geom, (np.zeros((100, 3)), np.broadcast_to(np.eye(3), (100, 3, 3))), (pos, rot))
    back = leg_fk_batch(geom, q_ik)
    np.testing.assert_allclose(back[0], pos, atol=1e-12)
    np.testing.assert_allclose(back[1], rot, atol=1e-12)
    with pytest.raises(ValueError, match="thigh"):
        dataclasses.replace(geom, thigh=-0.1)


@pytest.mark.parametrize("side", SIDES)
def test_unreachable_target(side):
    geom = teo_leg_geometry(side)
    hip = np.array(geom.hip_centre)
    pelvis = (np.zeros(3), np.eye(3))
    # sole so far below the hip that the ankle is 0.70 m away (reach 0.630 m)
    sole = hip + np.array([0.0, 0.0, -0.70]) + np.array(geom.ankle_to_sole)
    with pytest.raises(ValueError, match=r"hip-to-ankle distance 0\.7\d* m exceeds the leg's reach 0\.630\d* m"):
        leg_ik(geom, pelvis, (sole, np.eye(3)))
    # ankle at the hip: inside the shortest reach
    sole = hip + np.array(geom.ankle_to_sole)
    with pytest.raises(ValueError, match="shortest reach"):
        leg_ik(geom, pelvis, (sole, np.eye(3)))
    # batch: names the row
    good = leg_fk(geom, np.array([0.0, 0.0, -0.2, 0.4, -0.2, 0.0]))
    poses = (np.stack([good[0], hip + [0.0, 0.0, -0.8]]), np.stack([good[1], np.eye(3)]))
    with pytest.raises(ValueError, match="at row 1.*exceeds"):
        leg_ik_batch(geom, (np.zeros((2, 3)), np.stack([np.eye(3)] * 2)), poses)
    # full stretch is still reachable (rounding slack)
    straight = leg_fk(geom, np.zeros(6))
    np.testing.assert_allclose(leg_ik(geom, pelvis, straight), np.zeros(6), atol=1e-6)


# --------------------------------------------------------------------------------------------------------------
# HOAP-3: the same IK with HOAP-3's leg (no hip-yaw drop, no jog, sole centre off the ankle in x and y)
# --------------------------------------------------------------------------------------------------------------


def _hoap3_leg_joints(side: str) -> list[str]:
    from biped_envs.robots.hoap3 import HOAP3_LEG_JOINTS

    return [j for j in HOAP3_LEG_JOINTS if j.startswith(side + "_")]


def _sample_hoap3_q(side: str, rng: np.random.Generator, n: int) -> np.ndarray:
    """Joint angles inside HOAP-3's ranges (manual Table 6.4-1) on the IK's branch: knee flexed and the hip above
    the ankle in the ankle-pitch frame (HOAP-3's knee folds to 130 deg, so that has to be checked)."""
    from biped_envs.robots.hoap3 import build_hoap3_model

    m = build_hoap3_model()
    lo, hi = m.jnt_range[[m.joint(j).id for j in _hoap3_leg_joints(side)]].T
    lo, hi = lo.copy(), hi.copy()
    lo[3] = 0.02
    q = rng.uniform(lo, hi, size=(4 * n, 6))
    # the hip above the ankle in the ankle-pitch frame: L2 cos q5 + L1 cos(q4 + q5) > 0 (5 mm margin)
    above = 0.105 * np.cos(q[:, 4]) + 0.105 * np.cos(q[:, 3] + q[:, 4]) > 0.005
    assert above.sum() >= n
    return q[above][:n]


@pytest.mark.parametrize("side", SIDES)
def test_hoap3_geometry_matches_the_manual(side):
    from biped_envs.robots.hoap3 import HOAP3_SPEC

    pub = HOAP3_SPEC.published
    geom = hoap3_leg_geometry(side)
    sign = -1.0 if side == "right" else 1.0
    assert (geom.thigh, geom.shank, geom.shank_jog, geom.hip_yaw_to_roll) == (0.105, 0.105, 0.0, 0.0)
    np.testing.assert_allclose(geom.hip_offset, [-0.035, sign * 0.039, -0.055], atol=1e-15)
    assert 2.0 * abs(geom.hip_offset[1]) == pytest.approx(pub["hip_spacing"])
    # sole centre: 0.040 below the ankle, centred on the 0.108 x 0.073 outline (heel 0.040, outer edge 0.0415)
    np.testing.assert_allclose(geom.ankle_to_sole, [0.014, sign * 0.005, -0.040], atol=1e-15)
    assert geom.max_reach == pytest.approx(0.21)
    assert geom.min_reach == pytest.approx(0.0)
    # straight legs: the sole 0.305 m below the waist joint
    pos, rot = leg_fk(geom, np.zeros(6))
    assert pos[2] == pytest.approx(-pub["pelvis_height"])
    np.testing.assert_allclose(rot, np.eye(3))


@pytest.mark.parametrize("side", SIDES)
def test_hoap3_round_trip(side):
    geom = hoap3_leg_geometry(side)
    rng = np.random.default_rng(2024 + SIDES.index(side))
    qs = _sample_hoap3_q(side, rng, N)
    p0 = rng.normal(scale=0.3, size=(N, 3))
    r0 = np.stack([_random_rotation(rng) for _ in range(N)])
    pos, rot = leg_fk_batch(geom, qs)
    foot = (p0 + np.einsum("nij,nj->ni", r0, pos), r0 @ rot)
    q_ik = leg_ik_batch(geom, (p0, r0), foot)
    np.testing.assert_allclose(q_ik, qs, atol=1e-9)
    back = leg_fk_batch(geom, q_ik)
    np.testing.assert_allclose(back[0], pos, atol=1e-12)
    np.testing.assert_allclose(back[1], rot, atol=1e-12)
    for k in range(0, N, 37):
        np.testing.assert_allclose(leg_ik(geom, (p0[k], r0[k]), (foot[0][k], foot[1][k])), q_ik[k], atol=1e-12)


@pytest.mark.parametrize("side", SIDES)
def test_hoap3_ik_matches_mujoco_model(side):
    """leg_fk / leg_ik against the compiled HOAP-3 MJCF: the sole site relative to the pelvis (WAIST) site."""
    from biped_envs.robots.hoap3 import HOAP3_SPEC, build_hoap3_model

    rng = np.random.default_rng(77 + SIDES.index(side))
    _check_leg_against_model(build_hoap3_model(), hoap3_leg_geometry(side),
                             HOAP3_SPEC.feet[SIDES.index(side)].sole_site,
                             _hoap3_leg_joints(side), _sample_hoap3_q(side, rng, 50), rng)


def test_hoap3_unreachable_target_names_the_reach():
    geom = hoap3_leg_geometry("left")
    hip = np.array(geom.hip_centre)
    sole = hip + np.array([0.0, 0.0, -0.25]) + np.array(geom.ankle_to_sole)
    with pytest.raises(ValueError,
                       match=r"distance 0\.25 m exceeds the leg's reach 0\.21 m.*thigh 0\.105 m, shank 0\.105"):
        leg_ik(geom, (np.zeros(3), np.eye(3)), (sole, np.eye(3)))
    with pytest.raises(ValueError, match="side='middle'"):
        hoap3_leg_geometry("middle")


def test_mirrored_geometry_is_teo_geometry():
    """The shared mirroring helper reproduces TEO's left leg from its right-leg figures bit for bit."""
    right, left = teo_leg_geometry("right"), teo_leg_geometry("left")
    mirrored = mirrored_leg_geometry("left", hip_offset=right.hip_offset, hip_yaw_to_roll=right.hip_yaw_to_roll,
                                     thigh=right.thigh, shank=right.shank, shank_jog=right.shank_jog,
                                     ankle_to_sole=right.ankle_to_sole)
    assert mirrored == left
    assert left.hip_offset[1] == -right.hip_offset[1] and left.shank_jog == -right.shank_jog
