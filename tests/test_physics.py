"""Tests of biped_envs.physics: ZMP/CoP read-outs, support polygon, margins, models.

The MuJoCo cross-checks also pin down the sign conventions of MuJoCo's ``contact``,
``force`` and ``torque`` sensors that biped_envs relies on.
"""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from biped_envs import physics as ph

G = 9.81


# --------------------------------------------------------------------------------------
# zmp_from_wrench
# --------------------------------------------------------------------------------------


def _transport(torque_about_a, a, b, force):
    """Moment about b of a wrench given about a: tau_b = tau_a + (a - b) x f."""
    return torque_about_a + np.cross(a - b, force)


def test_point_force_zmp_independent_of_reference_point():
    rng = np.random.default_rng(0)
    n = 16
    x0 = np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n), np.zeros(n)])
    f = np.column_stack([rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(20, 200, n)])
    for _ in range(5):
        o = rng.uniform(-1.0, 1.0, (n, 3))
        o[:, 2] = rng.uniform(-0.01, 1.0, n)  # some slightly below the plane
        tau_o = _transport(np.zeros((n, 3)), x0, o, f)
        zmp, valid = ph.zmp_from_wrench(o, f, tau_o, 1.0)
        assert valid.all()
        np.testing.assert_allclose(zmp, x0[:, :2], atol=1e-12)


def test_point_force_above_ground_projects_along_force_line():
    # a force applied at height h: the ZMP is where its line of action meets z = 0
    p = np.array([[0.1, -0.2, 0.3]])
    f = np.array([[2.0, -1.0, 10.0]])
    zmp, valid = ph.zmp_from_wrench(p, f, np.zeros((1, 3)), 0.5)
    expect = p[0, :2] - p[0, 2] * f[0, :2] / f[0, 2]
    np.testing.assert_allclose(zmp[0], expect, atol=1e-14)
    assert valid[0]


def test_two_forces_force_weighted_average():
    p1, p2 = np.array([0.05, 0.02, 0.0]), np.array([-0.08, 0.11, 0.0])
    f1, f2 = np.array([0.0, 0.0, 30.0]), np.array([0.0, 0.0, 70.0])
    o = np.array([[0.3, -0.4, 0.2]])
    tau = np.cross(p1 - o[0], f1) + np.cross(p2 - o[0], f2)
    zmp, valid = ph.zmp_from_wrench(o, (f1 + f2)[None], tau[None], 1.0)
    expect = (p1[:2] * 30 + p2[:2] * 70) / 100
    np.testing.assert_allclose(zmp[0], expect, atol=1e-13)
    assert valid[0]


def test_invalid_when_normal_force_small_no_nan_no_warning():
    o = np.array([[0.1, 0.2, 0.0], [0.3, 0.4, 0.0], [0.5, 0.6, 0.01], [0.0, 0.0, 0.0]])
    f = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 1e-12], [0.0, 0.0, -5.0], [0.0, 0.0, 50.0]])
    tau = np.array([[1.0, 2.0, 0.0]] * 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        zmp, valid = ph.zmp_from_wrench(o, f, tau, np.array([1.0, 1.0, 1.0, 1.0]))
        zmp0, valid0 = ph.zmp_from_wrench(o, f, tau, 0.0)  # f_z = 0 with threshold 0
    assert valid.tolist() == [False, False, False, True]
    assert np.isfinite(zmp).all() and np.isfinite(zmp0).all()
    np.testing.assert_array_equal(zmp[:3], o[:3, :2])
    assert valid0.tolist() == [False, True, False, True]


def test_ft_rotation_to_world():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(5, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    rot = np.zeros((5, 9))
    for i in range(5):
        mujoco.mju_quat2Mat(rot[i], q[i])
    fl, tl = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    fw, tw = ph.ft_sensor_wrench_to_world(rot, fl, tl)
    fw2, tw2 = ph.ft_sensor_wrench_to_world(rot.reshape(5, 3, 3), fl, tl)
    for i in range(5):
        r = rot[i].reshape(3, 3)
        np.testing.assert_allclose(fw[i], r @ fl[i], atol=1e-14)
        np.testing.assert_allclose(tw[i], r @ tl[i], atol=1e-14)
    np.testing.assert_array_equal(fw, fw2)
    np.testing.assert_array_equal(tw, tw2)


def test_compensate_foot_mass_newton_euler_by_hand():
    # foot 1 kg, CoM 5 cm below and 2 cm ahead of the sensor, accelerating (1, 0, 2) m/s^2
    s = np.array([[0.0, 0.0, 0.06]])
    cf = np.array([[0.02, 0.0, 0.01]])
    fs = np.array([[3.0, -1.0, 100.0]])
    ts = np.array([[0.5, -0.2, 0.1]])
    fg, tg = ph.compensate_foot_mass(fs, ts, s, cf, 1.0, foot_acc=np.array([[1.0, 0.0, 2.0]]))
    np.testing.assert_allclose(fg[0], [4.0, -1.0, 100.0 + 2.0 + G])
    r = cf[0] - s[0]
    np.testing.assert_allclose(tg[0], ts[0] + np.cross(r, [1.0, 0.0, 2.0 + G]))
    # quasi-static default only removes the weight
    fg0, tg0 = ph.compensate_foot_mass(fs, ts, s, cf, np.array([1.0]))
    np.testing.assert_allclose(fg0[0], fs[0] + [0, 0, G])
    np.testing.assert_allclose(tg0[0], ts[0] + np.cross(r, [0, 0, G]))


def test_cop_from_ft_matches_spec_formula():
    d = 0.06
    s = np.array([[0.1, -0.05, d]])
    f = np.array([[4.0, -3.0, 150.0]])
    t = np.array([[1.5, -2.0, 0.3]])
    cop, valid = ph.cop_from_ft(s, f, t, 5.0)
    px = s[0, 0] + (-t[0, 1] - f[0, 0] * d) / f[0, 2]
    py = s[0, 1] + (t[0, 0] - f[0, 1] * d) / f[0, 2]
    np.testing.assert_allclose(cop[0], [px, py], atol=1e-15)
    assert valid[0]


def test_combine_cops():
    cops = np.array([[[0.0, 0.1], [0.2, -0.1]], [[0.0, 0.1], [0.2, -0.1]], [[1.0, 2.0], [3.0, 4.0]]])
    fz = np.array([[100.0, 300.0], [100.0, 300.0], [0.1, 0.0]])
    valid = np.array([[True, True], [True, False], [False, False]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p, ok = ph.combine_cops(cops, fz, valid, 5.0)
    np.testing.assert_allclose(p[0], [0.15, -0.05])
    np.testing.assert_allclose(p[1], [0.0, 0.1])
    assert ok.tolist() == [True, True, False]
    assert np.isfinite(p).all()


def test_combine_cops_equals_zmp_of_summed_wrench():
    # two foot wrenches; the ZMP of their sum equals the fz-weighted CoP average
    rng = np.random.default_rng(2)
    n = 10
    pts = rng.uniform(-0.2, 0.2, (n, 2, 3))
    pts[..., 2] = 0.0
    f = np.concatenate([rng.uniform(-5, 5, (n, 2, 2)), rng.uniform(10, 300, (n, 2, 1))], -1)
    tz = rng.normal(size=(n, 2))
    cops = np.empty((n, 2, 2))
    for k in range(2):
        tau = np.zeros((n, 3))
        tau[:, 2] = tz[:, k]
        cops[:, k], _ = ph.zmp_from_wrench(pts[:, k], f[:, k], tau, 1.0)
    p, ok = ph.combine_cops(cops, f[..., 2], np.ones((n, 2), bool), 1.0)
    o = np.zeros((n, 3))
    tau = np.cross(pts[:, 0], f[:, 0]) + np.cross(pts[:, 1], f[:, 1])
    tau[:, 2] += tz.sum(1)
    pz, okz = ph.zmp_from_wrench(o, f.sum(1), tau, 1.0)
    np.testing.assert_allclose(p, pz, atol=1e-12)
    assert ok.all() and okz.all()


# --------------------------------------------------------------------------------------
# MuJoCo cross-checks
# --------------------------------------------------------------------------------------

BOX_XML = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="box" pos="0.3 0.2 0.05">
      <freejoint/>
      <geom name="boxg" type="box" size="0.1 0.05 0.05" mass="2"/>
    </body>
  </worldbody>
  <sensor>
    <contact name="c_on_box" geom1="floor" body2="box" reduce="netforce" data="found force torque pos"/>
    <contact name="c_by_box" body1="box" reduce="netforce" data="found force torque pos"/>
  </sensor>
</mujoco>
"""


def _contact_force_wrench(m, d, body_id, origin):
    """Ground wrench on a body from mj_contactForce, about origin (world)."""
    f_tot, t_tot = np.zeros(3), np.zeros(3)
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
        if body_id not in (b1, b2):
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        frame = c.frame.reshape(3, 3)
        fw = frame.T @ f6[:3]  # on geom2
        tw = frame.T @ f6[3:]
        if b1 == body_id:
            fw, tw = -fw, -tw
        f_tot += fw
        t_tot += tw + np.cross(c.pos - origin, fw)
    return f_tot, t_tot


def _sensor(m, d, name):
    s = m.sensor(name)
    return d.sensordata[s.adr[0] : s.adr[0] + s.dim[0]].copy()


def test_mujoco_box_contact_sensor_contact_force_and_statics_agree():
    m = mujoco.MjModel.from_xml_string(BOX_XML)
    d = mujoco.MjData(m)
    bid = m.body("box").id
    fa = np.array([1.0, -0.5, -3.0])  # applied at the CoM
    ta = np.array([0.2, 0.4, 0.02])
    d.xfrc_applied[bid, :3] = fa
    d.xfrc_applied[bid, 3:] = ta
    for _ in range(2000):
        mujoco.mj_step(m, d)
    mujoco.mj_forward(m, d)
    # settled: statics apply (soft friction lets it creep, but at constant velocity)
    assert np.abs(d.qacc).max() < 1e-6 and np.abs(d.qvel).max() < 1e-3

    # (a) contact sensor: force on match2 (the box) by match1, world frame, about pos
    s = _sensor(m, d, "c_on_box")
    assert s[0] > 0  # found
    fa_s, ta_s, pos = s[1:4], s[4:7], s[7:10]
    zmp_a, va = ph.zmp_from_wrench(pos[None], fa_s[None], ta_s[None], 1.0)
    # sign convention: body1="box" alone reports the box's push on the floor
    s2 = _sensor(m, d, "c_by_box")
    np.testing.assert_allclose(s2[1:7], -s[1:7], atol=1e-12)
    np.testing.assert_allclose(s2[7:10], pos, atol=1e-12)
    assert fa_s[2] > 0  # ground pushes the box up

    # (b) mj_contactForce summed, about the world origin
    fb, tb = _contact_force_wrench(m, d, bid, np.zeros(3))
    np.testing.assert_allclose(fb, fa_s, atol=1e-9)
    zmp_b, vb = ph.zmp_from_wrench(np.zeros((1, 3)), fb[None], tb[None], 1.0)

    # (c) statics by hand: ground force f = -W, W = applied + weight at the CoM c;
    # zero horizontal moment about P = (px, py, 0):  tau_a + (c - P) x W = 0 (x, y rows)
    c = d.xipos[bid]
    w = fa + m.body_mass[bid] * m.opt.gravity
    px = c[0] - (c[2] * w[0] + ta[1]) / w[2]
    py = c[1] + (ta[0] - c[2] * w[1]) / w[2]

    assert va[0] and vb[0]
    # spec: all three within 1 mm; measured ~1e-10 m (MuJoCo 4.0.1)
    np.testing.assert_allclose(zmp_a[0], zmp_b[0], atol=1e-6)
    np.testing.assert_allclose(zmp_a[0], [px, py], atol=1e-5)
    np.testing.assert_allclose(zmp_b[0], [px, py], atol=1e-5)
    # the ZMP is really off-centre (not a trivial case)
    assert np.linalg.norm(zmp_a[0] - c[:2]) > 0.01


def _ft_model(topology: str, d_sensor: float) -> str:
    """Foot box on the floor with an F/T site at height d_sensor above the sole.

    ``foot_root``: the foot is the free root, the leg a welded child (site on the leg).
    ``foot_child``: the leg/pelvis is the free root, the foot a welded child (site on the
    foot) -- the usual humanoid tree. A 4 kg mass rides on x/y slides on top of the leg.
    The site frame is rotated so the local->world rotation is non-trivial.
    """
    hz = 0.02  # foot half height; sole at z = 0
    upper = """
        <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.02" mass="3"/>
        <body name="mass" pos="0 0 0.35">
          <joint name="sx" type="slide" axis="1 0 0" damping="5"/>
          <joint name="sy" type="slide" axis="0 1 0" damping="5"/>
          <geom type="sphere" size="0.04" mass="4" contype="0" conaffinity="0"/>
        </body>"""
    site = '<site name="ft" pos="0 0 {z}" euler="15 -20 80"/>'
    if topology == "foot_root":
        body = f"""
      <body name="foot" pos="0 0 {hz}"><freejoint/>
        <geom name="sole" type="box" size="0.1 0.05 {hz}" mass="1.0"/>
        <body name="leg" pos="0.01 0 {d_sensor - hz}">
          {site.format(z=0)}
          {upper}
        </body>
      </body>"""
    else:
        body = f"""
      <body name="leg" pos="0.01 0 {d_sensor}"><freejoint/>
        {upper}
        <body name="foot" pos="-0.01 0 {hz - d_sensor}">
          <geom name="sole" type="box" size="0.1 0.05 {hz}" mass="1.0" pos="0.005 0 0"/>
          <geom type="box" size="0.02 0.02 0.01" mass="0.2" pos="0.02 0 0.03"/>
          {site.format(z=d_sensor - hz)}
        </body>
      </body>"""
    return f"""
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    {body}
  </worldbody>
  <actuator>
    <position name="ax" joint="sx" kp="3000" kv="100"/>
    <position name="ay" joint="sy" kp="3000" kv="100"/>
  </actuator>
  <sensor>
    <force name="ft_f" site="ft"/>
    <torque name="ft_t" site="ft"/>
    <contact name="c_foot" geom1="floor" body2="foot" reduce="netforce" data="force torque pos"/>
  </sensor>
</mujoco>
"""


@pytest.mark.parametrize("topology", ["foot_root", "foot_child"])
def test_mujoco_ft_sensor_cop_matches_contact_sensor(topology):
    d_sensor = 0.06
    m = mujoco.MjModel.from_xml_string(_ft_model(topology, d_sensor))
    d = mujoco.MjData(m)
    foot = m.body("foot").id
    leg = m.body("leg").id
    sid = m.site("ft").id
    # the part below the sensor: the foot body (foot_root) / the foot subtree (foot_child)
    below_mass = m.body_subtreemass[foot] if topology == "foot_child" else m.body_mass[foot]
    # sign: the sensor reads the force on the site's body from its parent
    #   foot_root: site on the leg, parent = foot -> reading = foot on leg  (+)
    #   foot_child: site on the foot, parent = leg -> reading = leg on foot (-)
    sign = 1.0 if topology == "foot_root" else -1.0
    d.xfrc_applied[leg, :3] = [3.0, -2.0, 0.0]
    d.xfrc_applied[leg, 3:] = [0.3, 0.5, 0.0]

    def zmps():
        r = d.site_xmat[sid][None]
        fw, tw = ph.ft_sensor_wrench_to_world(
            r, _sensor(m, d, "ft_f")[None], _sensor(m, d, "ft_t")[None]
        )
        com = d.subtree_com[foot] if topology == "foot_child" else d.xipos[foot]
        fg, tg = ph.compensate_foot_mass(
            sign * fw, sign * tw, d.site_xpos[sid][None], com[None], below_mass
        )
        cop_ft, v1 = ph.cop_from_ft(d.site_xpos[sid][None], fg, tg, 1.0)
        c = _sensor(m, d, "c_foot")
        cop_c, v2 = ph.zmp_from_wrench(c[6:9][None], c[0:3][None], c[3:6][None], 1.0)
        assert v1[0] and v2[0]
        return cop_ft[0], cop_c[0], fg[0], c[0:3]

    for _ in range(1500):
        mujoco.mj_step(m, d)
    cop_ft, cop_c, fg, fc = zmps()
    np.testing.assert_allclose(fg, fc, atol=1e-6)  # compensated F/T == contact force
    np.testing.assert_allclose(cop_ft, cop_c, atol=1e-6)  # statically: exact
    assert abs(d.site_xpos[sid][2] - d_sensor) < 1e-3
    # the opposite sign convention is plainly wrong (negative normal force)
    r = d.site_xmat[sid][None]
    fw, _ = ph.ft_sensor_wrench_to_world(r, _sensor(m, d, "ft_f")[None], np.zeros((1, 3)))
    assert (-sign * fw[0, 2]) < 0 < sign * fw[0, 2]

    # sinusoidal motion of the upper mass (quasi-static compensation)
    errs, excursion = [], []
    for k in range(2000):
        t = k * m.opt.timestep
        d.ctrl[:] = [0.03 * np.sin(2 * np.pi * 1.0 * t), 0.005 * np.sin(2 * np.pi * 1.5 * t)]
        mujoco.mj_step(m, d)
        if k > 200:
            cop_ft, cop_c, _, _ = zmps()
            errs.append(np.linalg.norm(cop_ft - cop_c))
            excursion.append(cop_c)
    excursion = np.array(excursion)
    assert np.ptp(excursion[:, 0]) > 0.02  # the CoP really moves (several cm)
    # spec: < 1 mm; measured max ~1.7e-5 m (quasi-static foot compensation)
    assert max(errs) < 1e-4


def test_mujoco_model_zmp_from_centroidal_momentum_matches_contact():
    """model_zmp (incl. the L_dot terms) fed by MuJoCo subtree momenta == contact ZMP.

    Pins down the signs of the L_x' and L_y' terms: the upper mass swings in x and y on
    top of a standing leg, so both components of the centroidal angular momentum change.
    """
    m = mujoco.MjModel.from_xml_string(_ft_model("foot_child", 0.06))
    d = mujoco.MjData(m)
    root = m.body("leg").id
    mass = m.body_subtreemass[root]
    for _ in range(1000):
        mujoco.mj_step(m, d)
    dt = m.opt.timestep
    hist = []
    errs, errs_ct, lterm = [], [], []
    for k in range(2000):
        t = k * dt
        d.ctrl[:] = [0.03 * np.sin(2 * np.pi * 1.2 * t), 0.008 * np.sin(2 * np.pi * 1.5 * t)]
        mujoco.mj_forward(m, d)  # sensors and momenta of the state s_k
        mujoco.mj_subtreeVel(m, d)
        c = _sensor(m, d, "c_foot")
        cop_c, _ = ph.zmp_from_wrench(c[6:9][None], c[0:3][None], c[3:6][None], 1.0)
        hist.append(
            (cop_c[0], d.subtree_com[root].copy(), d.subtree_linvel[root].copy(),
             d.subtree_angmom[root].copy())
        )
        mujoco.mj_step(m, d)  # the forces of s_k take the momenta to s_{k+1}
    for k in range(len(hist) - 1):
        cop_c, com = hist[k][0], hist[k][1]
        acc = (hist[k + 1][2] - hist[k][2]) / dt
        ldot = (hist[k + 1][3] - hist[k][3]) / dt
        p = ph.model_zmp(com[None], acc[None], ldot[None], mass, -m.opt.gravity[2])
        p0 = ph.model_zmp(com[None], acc[None], np.zeros((1, 3)), mass, -m.opt.gravity[2])
        errs.append(np.linalg.norm(p[0] - cop_c))
        errs_ct.append(np.linalg.norm(p0[0] - cop_c))
        lterm.append(np.abs(p[0] - p0[0]))
    lterm = np.array(lterm)
    assert lterm[:, 0].max() > 2e-3 and lterm[:, 1].max() > 2e-3  # L_dot matters
    assert max(errs) < 1e-4  # measured ~1.1e-6 m
    assert max(errs_ct) > 2e-3  # dropping L_dot is visibly wrong (~2 cm)


# --------------------------------------------------------------------------------------
# Support polygon and margins
# --------------------------------------------------------------------------------------


def test_sole_corners_ccw_and_rotation():
    c = ph.sole_corners(np.array([[0.1, 0.2]]), np.array([0.0]), 0.2, 0.1)
    np.testing.assert_allclose(c[0], [[0.0, 0.15], [0.2, 0.15], [0.2, 0.25], [0.0, 0.25]])
    r = ph.sole_corners(np.zeros((3, 2, 2)), np.full((3, 2), np.pi / 2), 0.2, 0.1)
    assert r.shape == (3, 2, 4, 2)
    np.testing.assert_allclose(r[0, 0], [[0.05, -0.1], [0.05, 0.1], [-0.05, 0.1], [-0.05, -0.1]],
                               atol=1e-15)
    # CCW: positive shoelace area
    x, y = r[0, 0, :, 0], r[0, 0, :, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(0.02)


def _feet(centers, yaws, length=0.2, width=0.1):
    return ph.sole_corners(np.asarray(centers, float)[None], np.asarray(yaws, float)[None],
                           length, width)


def test_support_polygon_single_foot():
    corners = _feet([[0.1, 0.2], [5.0, 5.0]], [0.0, 0.3])
    v, n = ph.support_polygon(corners, np.array([[True, False]]))
    assert n[0] == 4
    np.testing.assert_allclose(v[0, :4], corners[0, 0], atol=1e-15)
    np.testing.assert_allclose(v[0, 4:], np.repeat(corners[0, 0, 3:4], 4, 0))  # padding


def test_support_polygon_two_parallel_feet():
    for gap_y in (0.1, 0.05):  # apart, and touching (shared inner corners)
        corners = _feet([[0.0, gap_y], [0.0, -gap_y]], [0.0, 0.0])
        v, n = ph.support_polygon(corners, np.array([[True, True]]))
        assert n[0] == 4
        outer = gap_y + 0.05
        np.testing.assert_allclose(
            v[0, :4], [[-0.1, -outer], [0.1, -outer], [0.1, outer], [-0.1, outer]], atol=1e-15
        )


def test_support_polygon_rotated_shifted_feet_hand_computed():
    # left foot at (0, 0.1), yaw 0; right foot at (0.1, -0.1) turned 90 degrees
    corners = _feet([[0.0, 0.1], [0.1, -0.1]], [0.0, np.pi / 2])
    v, n = ph.support_polygon(corners, np.array([[True, True]]))
    expect = [[-0.1, 0.05], [0.05, -0.2], [0.15, -0.2], [0.15, 0.0], [0.1, 0.15], [-0.1, 0.15]]
    assert n[0] == 6
    np.testing.assert_allclose(v[0, :6], expect, atol=1e-12)
    np.testing.assert_allclose(v[0, 6:], [expect[-1]] * 2, atol=1e-12)


def test_support_polygon_no_feet_and_mixed_batch():
    corners = np.concatenate([_feet([[0.0, 0.1], [0.0, -0.1]], [0.0, 0.0])] * 3)
    loaded = np.array([[False, False], [True, True], [False, True]])
    v, n = ph.support_polygon(corners, loaded)
    assert n.tolist() == [0, 4, 4]
    assert np.isfinite(v).all()
    np.testing.assert_array_equal(v[0], 0.0)
    pts = np.zeros((3, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        marg = ph.signed_distance_to_polygon(pts, v, n)
    assert marg[0] == ph.NO_SUPPORT_MARGIN
    assert marg[1] == pytest.approx(0.1)  # between the feet, inside the hull
    assert marg[2] == pytest.approx(-0.05)  # right foot only: 5 cm to its inner edge


def test_support_polygon_random_vs_scipy():
    rng = np.random.default_rng(3)
    n = 300
    centers = rng.uniform(-0.15, 0.15, (n, 2, 2))
    yaws = rng.uniform(-np.pi, np.pi, (n, 2))
    yaws[:20] = 0.0  # include axis-aligned (collinear-prone) cases
    centers[:20, :, 0] = 0.0
    corners = ph.sole_corners(centers, yaws, 0.2, 0.1)
    loaded = rng.random((n, 2)) < 0.8
    v, cnt = ph.support_polygon(corners, loaded)
    for i in range(n):
        pts = corners[i][loaded[i]].reshape(-1, 2)
        if len(pts) == 0:
            assert cnt[i] == 0
            continue
        hull = ConvexHull(pts)
        ref = pts[hull.vertices]  # CCW in 2-D
        assert cnt[i] == len(ref)
        # same cyclic order: align the start vertex
        got = v[i, : cnt[i]]
        j = int(np.argmin(np.linalg.norm(ref - got[0], axis=1)))
        np.testing.assert_allclose(got, np.roll(ref, -j, axis=0), atol=1e-12)


def test_margins_single_rectangle_by_hand():
    corners = _feet([[0.0, 0.0]], [0.0])
    v, n = ph.support_polygon(corners, np.array([[True]]))
    pts = np.array([[0.0, 0.0], [0.13, 0.09], [0.0, 0.08], [0.09, 0.0], [0.1, 0.02]])
    expect = [0.05, -0.05, -0.03, 0.01, 0.0]
    m1 = ph.signed_distance_to_polygon(pts, np.repeat(v, 5, 0), np.repeat(n, 5))
    m2 = ph.rectangle_margin(pts, 0.2, 0.1)
    np.testing.assert_allclose(m1, expect, atol=1e-12)
    np.testing.assert_allclose(m2, expect, atol=1e-12)
    # x_offset shifts the rectangle
    np.testing.assert_allclose(ph.rectangle_margin(np.array([[0.03, 0.0]]), 0.2, 0.1, 0.03), [0.05])


def test_margin_degenerate_point_and_segment():
    v = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]], [[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]])
    pts = np.array([[0.5, 0.2], [0.5, 0.1]])
    m = ph.signed_distance_to_polygon(pts, v, np.array([2, 1]))
    np.testing.assert_allclose(m, [-0.2, -0.4], atol=1e-15)
    on = ph.signed_distance_to_polygon(np.array([[0.3, 0.0]]), v[:1], np.array([2]))
    assert on[0] <= 0.0 and on[0] == pytest.approx(0.0)


def test_double_support_margin_and_corner_distance():
    corners = _feet([[0.0, 0.1], [0.1, -0.1]], [0.0, np.pi / 2])
    v, n = ph.support_polygon(corners, np.array([[True, True]]))
    # edge from (-0.1, 0.05) to (0.05, -0.2); a point between the feet
    a, b = np.array([-0.1, 0.05]), np.array([0.05, -0.2])
    p = np.array([0.02, 0.0])
    e = (b - a) / np.linalg.norm(b - a)
    d_edge = e[0] * (p - a)[1] - e[1] * (p - a)[0]
    expect = min(d_edge, 0.15 - 0.02, 0.15 - 0.0)  # that edge, x = 0.15 side, top y = 0.15
    m = ph.signed_distance_to_polygon(p[None], v, n)
    assert m[0] == pytest.approx(expect, abs=1e-12)
    # outside the corner (0.15, -0.2): Euclidean distance to the corner
    q = np.array([[0.18, -0.24]])
    assert ph.signed_distance_to_polygon(q, v, n)[0] == pytest.approx(-0.05, abs=1e-12)


def test_rectangle_margin_equals_polygon_distance_random():
    rng = np.random.default_rng(4)
    n = 2000
    length, width, off = 0.22, 0.12, 0.03
    pts = rng.uniform(-0.3, 0.3, (n, 2))
    corners = ph.sole_corners(np.tile([[off, 0.0]], (n, 1))[:, None], np.zeros((n, 1)), length,
                              width)
    v, cnt = ph.support_polygon(corners, np.ones((n, 1), bool))
    m_poly = ph.signed_distance_to_polygon(pts, v, cnt)
    m_rect = ph.rectangle_margin(pts, length, width, off)
    np.testing.assert_allclose(m_poly, m_rect, atol=1e-12)
    assert (m_rect > 0).any() and (m_rect < 0).any()
    # and in a rotated sole frame
    yaw, ctr = 0.7, np.array([0.1, -0.05])
    corners = ph.sole_corners(np.tile(ctr, (n, 1))[:, None], np.full((n, 1), yaw), length, width)
    v, cnt = ph.support_polygon(corners, np.ones((n, 1), bool))
    rot = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])  # world->local
    local = (pts - ctr) @ rot.T
    np.testing.assert_allclose(
        ph.signed_distance_to_polygon(pts, v, cnt), ph.rectangle_margin(local, length, width),
        atol=1e-12,
    )


# --------------------------------------------------------------------------------------
# Capture point, model ZMP, cart-table, kernels
# --------------------------------------------------------------------------------------


def test_capture_point_closed_form_and_lipm_invariance():
    com = np.array([[0.1, 0.0, 0.8], [0.0, 0.2, 0.5]])
    vel = np.array([[0.5, -0.2, 0.0], [-0.1, 0.3, 0.1]])
    xi = ph.capture_point(com, vel)
    w = np.sqrt(G / com[:, 2])
    np.testing.assert_allclose(xi, com[:, :2] + vel[:, :2] / w[:, None], atol=1e-15)
    np.testing.assert_allclose(ph.capture_point(com[:, :2], vel[:, :2], 0.8)[0], xi[0])
    np.testing.assert_allclose(ph.capture_point(com, vel, np.array([0.8, 0.5])), xi)
    # LIPM x'' = w^2 (x - p): with p = xi the CoM converges to xi; 1 cm off it diverges
    x0, v0, om = com[0, 0], vel[0, 0], w[0]
    t = 6.0

    def x_of(p):
        return p + (x0 - p) * np.cosh(om * t) + v0 / om * np.sinh(om * t)

    assert abs(x_of(xi[0, 0]) - xi[0, 0]) < 1e-6
    assert abs(x_of(xi[0, 0] + 0.01) - xi[0, 0]) > 1.0
    with pytest.raises(ValueError):
        ph.capture_point(com[:, :2], vel[:, :2])


def test_model_zmp_reduces_to_cart_table():
    rng = np.random.default_rng(6)
    n, zc = 20, 0.32
    com = np.column_stack([rng.normal(size=(n, 2)) * 0.1, np.full(n, zc)])
    acc = np.column_stack([rng.normal(size=(n, 2)), np.zeros(n)])
    p1 = ph.model_zmp(com, acc, np.zeros((n, 3)), 8.0, G)
    p2 = ph.cart_table_zmp(com[:, :2], acc[:, :2], zc, G)
    np.testing.assert_allclose(p1, p2, atol=1e-15)
    np.testing.assert_allclose(p2, com[:, :2] - zc / G * acc[:, :2])


def test_model_zmp_consistent_with_wrench_zmp():
    # ground wrench at P on z = 0: f = m (c'' + g e_z); about the CoM, tau = L_dot
    rng = np.random.default_rng(7)
    n, mass = 50, 60.0
    p = np.column_stack([rng.uniform(-0.2, 0.2, (n, 2)), np.zeros(n)])
    com = np.column_stack([rng.uniform(-0.2, 0.2, (n, 2)), rng.uniform(0.3, 1.0, n)])
    acc = rng.normal(size=(n, 3))
    f = mass * (acc + [0.0, 0.0, G])
    ldot = np.cross(p - com, f)
    ldot[:, 2] += rng.normal(size=n)  # any free vertical moment at the ZMP
    np.testing.assert_allclose(ph.model_zmp(com, acc, ldot, mass, G), p[:, :2], atol=1e-12)
    z, ok = ph.zmp_from_wrench(com, f, ldot, 1.0)
    np.testing.assert_allclose(z, p[:, :2], atol=1e-12)
    assert ok.all()
    # free fall: finite fallback
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ff = ph.model_zmp(com[:1], np.array([[0.0, 0.0, -G]]), ldot[:1], mass, G)
    np.testing.assert_array_equal(ff, com[:1, :2])


def test_kernels():
    m = np.array([-1.0, -0.01, 0.0, 0.01, 0.05, 1.0])
    k = ph.zmp_kernel(m, 0.02)
    assert ((k >= 0) & (k <= 1)).all()
    np.testing.assert_allclose(k[:3], 0.0)
    assert k[3] == pytest.approx(1 - np.exp(-0.5))
    assert np.all(np.diff(k) >= 0)
    np.testing.assert_allclose(ph.outside_penalty(m), [1.0, 0.01, 0, 0, 0, 0])
    assert ph.outside_penalty(np.array([ph.NO_SUPPORT_MARGIN]))[0] == 1.0
