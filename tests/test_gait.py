"""Footstep plans, ZMP reference, swing feet, support phases and the walking pattern generator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped_envs.gait import (DOUBLE_SUPPORT, FEET, FINAL_STANCE, LEFT, RIGHT, SINGLE_LEFT,
                             SINGLE_RIGHT, FootstepPlan, GaitParameters, SupportPhaseMachine,
                             WalkingPatternGenerator, foot_poses, max_step_length, plan_footsteps,
                             plan_from_velocity, sample_zmp_reference, support_phase,
                             swing_trajectory, validate_plan, zmp_reference)
from biped_envs.physics import rectangle_margin

# HOAP-3 sole 0.108 x 0.073 m (HOAP-3 instruction manual, foot outline); legs 0.105 + 0.105 m
SOLE = (0.108, 0.073)
WIDTH = 0.088


# ------------------------------------------------------------------ footstep plans
def test_forward_plan_has_half_steps_at_both_ends() -> None:
    plan = plan_footsteps(4, 0.08, WIDTH)
    assert plan.positions.shape == (7, 2) and plan.n_steps == 5
    np.testing.assert_allclose(plan.positions[:, 0], [0, 0, 0.08, 0.16, 0.24, 0.32, 0.32])
    np.testing.assert_allclose(np.abs(plan.positions[:, 1]), WIDTH / 2)
    assert list(plan.side) == [RIGHT, LEFT, RIGHT, LEFT, RIGHT, LEFT, RIGHT]
    # displacement of each swing foot: one step length first and last, a stride in between
    moved = np.linalg.norm(plan.positions[2:] - plan.positions[:-2], axis=1)
    np.testing.assert_allclose(moved, [0.08, 0.16, 0.16, 0.16, 0.08])
    validate_plan(plan, *SOLE, reach=max_step_length(0.21, 0.19))
    assert plan.duration == pytest.approx(plan.initial_hold + 5 * 1.0 + plan.double_support
                                          + plan.final_hold)


def test_turning_and_lateral_plans() -> None:
    turn = plan_footsteps(6, 0.05, WIDTH, turn_deg=10.0)
    np.testing.assert_allclose(np.degrees(turn.yaw[2:8]), [10, 20, 30, 40, 50, 60])
    # each foot is beside the path, step_width/2 from the centre pose, across the heading
    for i in range(2, 8):
        c, s = math.cos(turn.yaw[i]), math.sin(turn.yaw[i])
        pair = turn.positions[i] - turn.positions[i - 1]
        across = -s * pair[0] + c * pair[1]
        assert abs(abs(across) - WIDTH) < 0.02
    side = plan_footsteps(4, 0.0, WIDTH, lateral=0.01)
    assert side.side[2] == LEFT            # sideways to the left: the left foot leads
    centre = lambda p: p.positions[-2:].mean(axis=0) - p.positions[:2].mean(axis=0)  # noqa: E731
    np.testing.assert_allclose(centre(side), [0.0, 0.04], atol=1e-15)
    validate_plan(side, *SOLE)
    stop = plan_footsteps(0, 0.08, WIDTH)
    assert stop.n_steps == 0 and stop.positions.shape == (2, 2)


def test_plan_from_velocity_equals_step_plan() -> None:
    v = plan_from_velocity(0.08, 5, WIDTH, vy=0.01, yaw_rate=0.1)
    p = plan_footsteps(5, 0.08, WIDTH, turn_deg=math.degrees(0.1), lateral=0.01)
    np.testing.assert_allclose(v.positions, p.positions)
    np.testing.assert_allclose(v.touch_down, p.touch_down)


def test_plan_validation_errors() -> None:
    with pytest.raises(ValueError, match="at least the initial stance pair"):
        FootstepPlan(np.zeros((0, 2)), np.zeros(0), np.zeros(0, np.int8), np.zeros(0), np.zeros(0),
                     0.3, 0.7, 1.5, 1.5)
    with pytest.raises(ValueError, match="overlaps the stance sole"):
        validate_plan(plan_footsteps(3, 0.08, 0.06), *SOLE)          # feet closer than a sole
    with pytest.raises(ValueError, match="overlaps the stance sole"):
        validate_plan(plan_footsteps(3, 0.0, WIDTH, lateral=-0.03), *SOLE)  # right foot crosses in
    with pytest.raises(ValueError, match="reach"):
        validate_plan(plan_footsteps(3, 0.2, WIDTH), *SOLE, reach=max_step_length(0.21, 0.19))
    with pytest.raises(ValueError, match="empty plan"):
        validate_plan(plan_footsteps(0, 0.08, WIDTH), *SOLE, min_steps=1)
    with pytest.raises(ValueError, match="steps"):
        plan_footsteps(-1, 0.08, WIDTH)
    with pytest.raises(ValueError, match="step_width"):
        plan_footsteps(2, 0.08, 0.0)
    with pytest.raises(ValueError, match="hip_height"):
        max_step_length(0.21, 0.25)
    assert max_step_length(0.21, 0.19) == pytest.approx(2 * math.sqrt(0.21 ** 2 - 0.19 ** 2))


# ------------------------------------------------------------------ ZMP reference
def test_zmp_reference_rests_on_the_stance_sole_and_blends_smoothly() -> None:
    plan = plan_footsteps(4, 0.08, WIDTH)
    # mid single support of swing step i: ZMP at the centre of stance footstep i - 1
    for i in range(2, plan.positions.shape[0]):
        mid = 0.5 * (plan.lift_off[i] + plan.touch_down[i])
        p, v = zmp_reference(plan, mid)
        np.testing.assert_allclose(p, plan.positions[i - 1], atol=1e-15)
        np.testing.assert_allclose(v, 0.0, atol=1e-15)
        # double support: zero rate at both ends, the halfway point at the middle
        t0, t1 = plan.lift_off[i] - plan.double_support, plan.lift_off[i]
        _, v01 = zmp_reference(plan, np.array([t0, t1]))
        np.testing.assert_allclose(v01, 0.0, atol=1e-12)
        np.testing.assert_allclose(zmp_reference(plan, 0.5 * (t0 + t1))[0],
                                   0.5 * (zmp_reference(plan, t0)[0] + zmp_reference(plan, t1)[0]),
                                   atol=1e-12)
    t, p = sample_zmp_reference(plan, 0.005, pad=10)
    np.testing.assert_allclose(p[:int(plan.initial_hold / 0.005)], 0.0, atol=1e-15)  # initial hold
    final = np.broadcast_to(0.5 * (plan.positions[-1] + plan.positions[-2]), (30, 2))
    np.testing.assert_allclose(p[-30:], final, atol=1e-15)
    # no jumps: consecutive samples differ by less than the peak blend speed times T
    peak = 1.875 * np.linalg.norm(np.diff(plan.positions, axis=0), axis=1).max() / plan.double_support
    assert np.linalg.norm(np.diff(p, axis=0), axis=1).max() <= peak * 0.005 + 1e-12
    # finite differences agree with the returned rate (second method)
    tt = np.linspace(0, plan.duration, 997)
    h = 1e-6
    fd = (zmp_reference(plan, tt + h)[0] - zmp_reference(plan, tt - h)[0]) / (2 * h)
    np.testing.assert_allclose(fd, zmp_reference(plan, tt)[1], atol=1e-5)


def test_zmp_reference_inside_support_polygon_in_single_support() -> None:
    plan = plan_footsteps(6, 0.08, WIDTH, turn_deg=8.0)
    t = np.arange(0, plan.duration, 0.005)
    p, _ = zmp_reference(plan, t)
    phase, step, _ = support_phase(plan, t)
    single = (phase == SINGLE_LEFT) | (phase == SINGLE_RIGHT)
    stance = step[single] + 1
    d = p[single] - plan.positions[stance]
    yaw = plan.yaw[stance]
    local = np.stack([np.cos(yaw) * d[:, 0] + np.sin(yaw) * d[:, 1],
                      -np.sin(yaw) * d[:, 0] + np.cos(yaw) * d[:, 1]], axis=1)
    assert np.all(rectangle_margin(local, *SOLE) > 0.03)


# ------------------------------------------------------------------ swing feet
def test_swing_boundary_conditions() -> None:
    p0, p1 = np.array([0.0, -0.044]), np.array([0.16, -0.044])
    y0, y1 = math.radians(170.0), math.radians(-170.0)
    tau = np.array([0.0, 0.5, 1.0])
    pos, vel, acc, yaw, yaw_rate = swing_trajectory(p0, p1, y0, y1, tau, 0.7, 0.02)
    np.testing.assert_allclose(pos[0], [0.0, -0.044, 0.0], atol=1e-15)
    np.testing.assert_allclose(pos[2], [0.16, -0.044, 0.0], atol=1e-15)
    np.testing.assert_allclose(vel[[0, 2]], 0.0, atol=1e-15)
    np.testing.assert_allclose(acc[[0, 2]], 0.0, atol=1e-15)
    assert pos[1, 2] == pytest.approx(0.02) and pos[1, 0] == pytest.approx(0.08)
    # yaw takes the short way through 180 deg, not through 0
    assert abs(math.degrees(yaw[1])) == pytest.approx(180.0)
    assert yaw_rate[0] == 0.0 and yaw_rate[2] == 0.0
    # derivatives against finite differences (second method)
    tt = np.linspace(0.01, 0.99, 50)
    h = 1e-6
    f = lambda x: swing_trajectory(p0, p1, y0, y1, x, 0.7, 0.02)  # noqa: E731
    fd_v = (f(tt + h)[0] - f(tt - h)[0]) / (2 * h * 0.7)
    fd_a = (f(tt + h)[1] - f(tt - h)[1]) / (2 * h * 0.7)
    np.testing.assert_allclose(fd_v, f(tt)[1], atol=1e-6)
    np.testing.assert_allclose(fd_a, f(tt)[2], atol=1e-4)


def test_feet_rest_in_stance_and_only_swing_foot_lifts() -> None:
    plan = plan_footsteps(4, 0.08, WIDTH, turn_deg=5.0)
    t = np.arange(0, plan.duration, 0.005)
    pos, vel, yaw = foot_poses(plan, t, 0.02)
    phase, step, _ = support_phase(plan, t)
    for f, sd in enumerate(FEET):
        support = SINGLE_LEFT if sd == LEFT else SINGLE_RIGHT
        swinging = ((phase == SINGLE_LEFT) | (phase == SINGLE_RIGHT)) & (phase != support)
        assert np.all(pos[~swinging, f, 2] == 0.0) and np.all(pos[swinging, f, 2] >= 0.0)
        assert np.all(vel[phase == support, f] == 0.0)
        # a stance foot sits exactly on its footstep
        on = phase == support
        np.testing.assert_allclose(pos[on, f, :2], plan.positions[step[on] + 1], atol=1e-15)
        np.testing.assert_allclose(yaw[on, f], plan.yaw[step[on] + 1], atol=1e-15)
        last = np.flatnonzero(plan.side == sd)[-1]     # at the end: on its last footstep
        np.testing.assert_allclose(pos[-1, f, :2], plan.positions[last], atol=1e-15)


# ------------------------------------------------------------------ phases
def test_phase_sequence_and_state_machine() -> None:
    plan = plan_footsteps(3, 0.08, WIDTH)
    T = 0.005
    t = np.arange(int(round(plan.duration / T)) + 1) * T
    phase, step, tin = support_phase(plan, t)
    changes = np.flatnonzero(np.diff(phase)) + 1
    seq = [int(phase[0])] + [int(phase[c]) for c in changes]
    # first swing is the right foot: the left one supports
    assert seq == [DOUBLE_SUPPORT, SINGLE_LEFT, DOUBLE_SUPPORT, SINGLE_RIGHT, DOUBLE_SUPPORT,
                   SINGLE_LEFT, DOUBLE_SUPPORT, SINGLE_RIGHT, FINAL_STANCE]
    np.testing.assert_allclose(t[changes], [1.8, 2.5, 2.8, 3.5, 3.8, 4.5, 4.8, 5.5], atol=1e-9)
    assert step[-1] == plan.n_steps
    # the machine (advanced tick by tick, rows started at different times) matches the table
    m = SupportPhaseMachine(plan, T, 3)
    starts = [0, 40, 333]
    log = np.zeros((3, t.size, 3))
    for k in range(t.size + 333):
        for r, s in enumerate(starts):
            if k == s:
                m.reset(np.array([r]))
            if 0 <= k - s < t.size:
                log[r, k - s] = (m.phase[r], m.step[r], m.time_in_phase[r])
        m.advance()
    for r in range(3):
        np.testing.assert_array_equal(log[r, :, 0], phase)
        np.testing.assert_array_equal(log[r, :, 1], step)
        np.testing.assert_allclose(log[r, :, 2], tin, atol=1e-9)
    assert support_phase(plan_footsteps(0, 0.08, WIDTH), 3.0)[0] == FINAL_STANCE


# ------------------------------------------------------------------ pattern generator
def _ik_double(pelvis: np.ndarray, pelvis_yaw: np.ndarray, feet: np.ndarray,
               feet_yaw: np.ndarray) -> np.ndarray:
    """Test double for a leg IK: the feet relative to the pelvis in the pelvis yaw frame (6 'joints')."""
    d = feet - pelvis[:, None, :]
    c, s = np.cos(pelvis_yaw)[:, None], np.sin(pelvis_yaw)[:, None]
    local = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1], d[..., 2]], -1)
    return local.reshape(pelvis.shape[0], 6)


def test_batched_generator_rows_equal_single_trajectory_bitwise() -> None:
    plan = plan_footsteps(3, 0.08, WIDTH, turn_deg=5.0)
    gen = WalkingPatternGenerator(plan, GaitParameters(), n_envs=4, ik=_ik_double)
    ref = gen.trajectory()
    n = gen.n_ticks
    late = 57
    rows = {key: [[] for _ in range(4)] for key in ("com", "zmp", "feet_pos", "phase", "joint_targets")}
    for k in range(n + late):
        if k == late:
            gen.reset(np.array([2]))
        out = gen.tick()
        assert out.joint_targets is not None and out.joint_targets.shape == (4, 6)
        for r in range(4):
            kk = k - late if r == 2 else k
            if 0 <= kk < n and (r != 2 or k >= late):
                for key in rows:
                    rows[key][r].append(getattr(out, key)[r])
    for r in range(4):
        for key in ("com", "zmp", "feet_pos", "phase", "joint_targets"):
            a = np.array(rows[key][r][:n])
            assert np.array_equal(a, ref[key][:len(a)]), (r, key)
    assert ref["com"][-1, 0] == pytest.approx(plan.positions[-2:, 0].mean(), abs=1e-3)


def test_batched_two_stage_rows_equal_single_rows() -> None:
    params = GaitParameters()
    c2 = params.gains().C[2]
    plan = plan_footsteps(2, 0.08, WIDTH)
    mb = lambda c, v, a: c + 1.05 * c2 * a + 0.01  # noqa: E731
    gen = WalkingPatternGenerator(plan, params, n_envs=3, second_stage=True, multibody_zmp=mb)
    ref = gen.trajectory()
    outs = np.array([gen.tick().com for _ in range(gen.n_ticks)])
    for r in range(3):
        assert np.array_equal(outs[:, r], ref["com"])
    # one row restarted: it walks the plan again from rest, the others hold their final stance
    gen.reset(np.array([1]))
    outs = np.array([gen.tick().com for _ in range(gen.n_ticks)])
    assert np.array_equal(outs[:, 1], ref["com"])
    assert np.array_equal(outs[:, 0], outs[:, 2]) and not np.array_equal(outs[:, 0], outs[:, 1])


def test_generator_outputs_and_errors() -> None:
    plan = plan_footsteps(2, 0.08, WIDTH)
    gen = WalkingPatternGenerator(plan, n_envs=2)
    out = gen.tick()
    assert out.com.shape == (2, 3) and out.feet_pos.shape == (2, 2, 3) and out.phase.shape == (2,)
    assert np.all(out.com[:, 2] == 0.32) and out.joint_targets is None
    tr = gen.trajectory()
    # CoM ends at rest above the middle of the final stance
    np.testing.assert_allclose(tr["com"][-1, :2], plan.positions[-2:].mean(axis=0), atol=1e-3)
    assert np.abs(tr["com_vel"][-1]).max() < 1e-3
    with pytest.raises(ValueError, match="initial_hold"):
        WalkingPatternGenerator(plan_footsteps(2, 0.08, WIDTH, initial_hold=0.5))
    with pytest.raises(ValueError, match="z_c"):
        GaitParameters(z_c=-0.1)
    with pytest.raises(ValueError, match="R"):
        GaitParameters(R=0.0)
    with pytest.raises(ValueError, match="Qe"):
        GaitParameters(Qe=float("nan"))


def test_pattern_zmp_inside_support_polygon_of_loaded_feet() -> None:
    """The planned ZMP (reference and the cart-table output C x) stays inside the convex hull of
    the soles in contact at every sample (double support: both soles; single: the stance sole)."""
    from biped_envs.physics import signed_distance_to_polygon, sole_corners, support_polygon
    plan = plan_footsteps(6, 0.08, WIDTH, turn_deg=6.0)
    tr = WalkingPatternGenerator(plan).trajectory()
    feet = tr["feet_pos"]
    corners = sole_corners(feet[:, :, :2], tr["feet_yaw"], *SOLE)           # (n, 2, 4, 2)
    loaded = feet[:, :, 2] == 0.0
    verts, count = support_polygon(corners, loaded)
    for key in ("zmp_ref", "zmp"):
        margin = signed_distance_to_polygon(tr[key], verts, count)
        assert margin.min() > 0.02, key
