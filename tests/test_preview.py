"""Preview control of the cart-table model (Kajita et al. 2003, ICRA) and its second stage."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped_envs.gait.preview import (PreviewController, PreviewGains, cart_table_matrices,
                                        preview_gains, preview_samples)
from biped_envs.gait import GaitParameters, WalkingPatternGenerator, plan_footsteps
from biped_envs.physics import cart_table_zmp

# Published gains for T = 5 ms, z_c = 0.814 m, Qe = 1, Qx = 0, R = 1e-6, N = 320 (Kajita 2003 setting)
REF_GI = 618.7
REF_GX = (72719.0, 21550.0, 177.0)
REF_MINUS_GP = (618.7, 777.5, 952.3, 1082.3, 1155.3, 1181.4)
REF_MINUS_GP_END = 5.03


def test_gains_match_reference_values() -> None:
    gi, gx, gp = preview_gains(0.005, 0.814, g=9.81, Qe=1.0, Qx=0.0, R=1e-6, n_preview=320)
    assert gp.shape == (320,)
    assert abs(gi - REF_GI) / REF_GI < 1e-3
    np.testing.assert_allclose(gx, REF_GX, rtol=1e-3)
    np.testing.assert_allclose(-gp[:6], REF_MINUS_GP, rtol=1e-3)
    # the reference value is quoted to three digits only
    assert abs(-gp[-1] - REF_MINUS_GP_END) / REF_MINUS_GP_END < 2e-3
    assert gp[0] == -gi


def test_gains_satisfy_the_riccati_optimality() -> None:
    """Second method: the gains come from iterating the Riccati difference equation to its fixed
    point, not from scipy's DARE (Katayama 1985 augmented system)."""
    T, z_c, R = 0.005, 0.32, 1e-6
    a, b, c = cart_table_matrices(T, z_c)
    at = np.block([[np.ones((1, 1)), (c @ a)[None, :]], [np.zeros((3, 1)), a]])
    bt = np.concatenate([[c @ b], b])[:, None]
    q = np.diag([1.0, 0.0, 0.0, 0.0])
    p = np.eye(4)
    for _ in range(200000):
        s = 1.0 / (R + float(bt[:, 0] @ p @ bt[:, 0]))
        p_new = at.T @ p @ at - s * (at.T @ p @ bt) @ (bt.T @ p @ at) + q
        if np.max(np.abs(p_new - p)) < 1e-12 * np.max(np.abs(p_new)):
            p = p_new
            break
        p = p_new
    k = s * (bt.T @ p @ at)[0]  # Delta u = -k [e; dx]
    gi, gx, _ = preview_gains(T, z_c, R=R, n_preview=10)
    np.testing.assert_allclose(k[0], gi, rtol=1e-6)
    np.testing.assert_allclose(k[1:], gx, rtol=1e-6)


@pytest.mark.parametrize("kwargs, match", [
    ({"z_c": 0.0}, "z_c"), ({"z_c": -0.3}, "z_c"), ({"z_c": 0.5, "max_height": 0.4}, "max_height"),
    ({"R": 0.0}, "R"), ({"R": -1e-6}, "R"), ({"Qe": math.nan}, "Qe"), ({"Qx": math.inf}, "Qx"),
    ({"T": 0.0}, "T"), ({"n_preview": 0}, "n_preview"),
])
def test_gain_design_rejects_bad_input(kwargs: dict, match: str) -> None:
    args = {"T": 0.005, "z_c": 0.32}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        preview_gains(**args)


def test_preview_time_shorter_than_period_rejected() -> None:
    with pytest.raises(ValueError, match="preview_time"):
        preview_samples(0.004, 0.005)
    with pytest.raises(ValueError, match="preview_time"):
        PreviewGains.design(0.005, 0.32, 0.001)
    assert preview_samples(0.75, 0.005) == 150


def test_thesis_cart_table_check() -> None:
    """Thesis §3.3.4.4: constant accelerations 0.01 m/s^2 (x) and 0.02 m/s^2 (y) for 2 s. The
    discrete cart-table model driven with zero jerk gives p = C x; it equals the cart-table
    equation p = c - (z_c/g) c_ddot of biped_envs.physics and the closed-form motion of the cart
    c(t) = a t^2 / 2."""
    T, z_c, g = 0.005, 0.32, 9.81
    acc = np.array([0.01, 0.02])
    pc = PreviewController(PreviewGains.design(T, z_c, 0.1), (2,))
    a, b, c = cart_table_matrices(T, z_c, g)
    x = np.zeros((2, 3))
    x[:, 2] = acc
    t = np.arange(401) * T
    zmp_model, com, com_acc = [], [], []
    for _ in t:
        zmp_model.append(x @ c)
        com.append(x[:, 0].copy())
        com_acc.append(x[:, 2].copy())
        x = x @ a.T  # zero jerk
    zmp_model, com, com_acc = map(np.array, (zmp_model, com, com_acc))
    np.testing.assert_allclose(com, 0.5 * acc * t[:, None] ** 2, atol=1e-15)
    np.testing.assert_allclose(zmp_model, cart_table_zmp(com, com_acc, z_c, g), atol=1e-15)
    np.testing.assert_allclose(zmp_model, 0.5 * acc * t[:, None] ** 2 - z_c / g * acc, atol=1e-15)
    assert pc.gains.C[2] == pytest.approx(-z_c / g)
    # at t = 2 s the cart has moved 2 cm / 4 cm and the ZMP trails by z_c a / g
    assert com[-1] == pytest.approx([0.02, 0.04])


def _walk(z_c: float, preview_time: float, steps: int, step_length: float, width: float,
          **plan_kw: float) -> dict[str, np.ndarray]:
    plan = plan_footsteps(steps, step_length, width, initial_hold=max(1.5, preview_time),
                          final_hold=max(1.5, preview_time), **plan_kw)
    gen = WalkingPatternGenerator(plan, GaitParameters(T=0.005, z_c=z_c, preview_time=preview_time))
    return gen.trajectory()


def _errors(tr: dict[str, np.ndarray], z_c: float) -> np.ndarray:
    # the generator's ZMP must be the cart-table output p = C x of its CoM
    np.testing.assert_allclose(tr["zmp"], cart_table_zmp(tr["com"][:, :2], tr["com_acc"][:, :2], z_c),
                               atol=1e-12)
    return np.abs(tr["zmp"] - tr["zmp_ref"])


def _rms(e: np.ndarray) -> float:
    """RMS of the planar error vector (both axes together; stricter than per axis)."""
    return math.sqrt(np.mean(np.sum(e ** 2, axis=1)))


def test_tracking_hrp2_like_walk() -> None:
    """Kajita 2003's setting: z_c = 0.814 m, 1.6 s preview, 0.3 m steps: RMS error <= 1 mm."""
    tr = _walk(0.814, 1.6, 6, 0.3, 0.19, single_support=0.7, double_support=0.3)
    e = _errors(tr, 0.814)
    assert _rms(e) <= 1e-3
    assert tr["com"][-1, 0] == pytest.approx(1.8, abs=1e-3)   # ends above the final stance


def test_tracking_hoap3_setting() -> None:
    """Thesis §6.4.2: HOAP-3, CoG 0.32 m, 0.75 s preview, 8 cm steps, 12 steps: RMS <= 1 mm,
    max <= 2 mm (per axis)."""
    tr = _walk(0.32, 0.75, 12, 0.08, 0.088)
    e = _errors(tr, 0.32)
    assert _rms(e) <= 1e-3
    assert e.max() <= 2e-3          # per axis


def test_short_preview_tracks_worse_but_stays_bounded() -> None:
    """Kajita 2003 Fig. 8: a preview much shorter than needed tracks poorly but stays stable."""
    long_e = _errors(_walk(0.814, 1.6, 4, 0.3, 0.19), 0.814)
    short = _walk(0.814, 0.4, 4, 0.3, 0.19)
    short_e = _errors(short, 0.814)
    assert short_e.max() > 3 * long_e.max()
    assert np.all(np.isfinite(short["com"])) and short_e.max() < 0.2


def test_batched_rows_equal_single_rows_bitwise() -> None:
    gains = PreviewGains.design(0.005, 0.32, 0.75)
    rng = np.random.default_rng(3)
    w = rng.normal(scale=0.05, size=(50, 5, 2, gains.n_preview + 1))
    big = PreviewController(gains, (5, 2))
    big.reset((), rng.normal(size=(5, 2)))
    singles = [PreviewController(gains, (1,)) for _ in range(10)]
    for i, s in enumerate(singles):
        s.reset((), big.state[i // 2, i % 2, 0])
    for k in range(50):
        if k == 20:  # reset one row mid-run
            big.reset((3, 1), 0.25)
            singles[7].reset((), 0.25)
        out = big.step(w[k])
        for i, s in enumerate(singles):
            o = s.step(w[k, i // 2, i % 2][None])
            for a, b in zip(out, o):
                assert a[i // 2, i % 2] == b[0]


def test_second_stage_removes_constant_multibody_offset() -> None:
    """Kajita 2003 §3.4: with a multibody ZMP offset from the cart-table ZMP (HRP-2P: up to 2.3 cm
    in x and 1.6 cm in y), the second stage moves the CoM so that the multibody ZMP tracks."""
    offset = np.array([0.023, 0.016])[:, None]
    params = GaitParameters(T=0.005, z_c=0.32, preview_time=0.75)
    c2 = params.gains().C[2]

    def multibody(c: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return c + c2 * a + offset

    plan = plan_footsteps(6, 0.08, 0.088)
    one = WalkingPatternGenerator(plan, params).trajectory()
    two = WalkingPatternGenerator(plan, params, second_stage=True, multibody_zmp=multibody).trajectory()
    e1 = np.linalg.norm(one["zmp"] + offset.T - one["zmp_ref"], axis=1)
    e2 = np.linalg.norm(two["zmp"] + offset.T - two["zmp_ref"], axis=1)
    assert math.sqrt(np.mean(e1 ** 2)) > 0.025
    assert math.sqrt(np.mean(e2 ** 2)) < 1e-3
    np.testing.assert_allclose(two["com"][-1, :2] - one["com"][-1, :2], -offset[:, 0], atol=1e-4)


def test_second_stage_reduces_height_mismatch_error() -> None:
    """A multibody ZMP that behaves like a 10 % taller pendulum (a motion-dependent error):
    the second stage reduces the multibody tracking error several-fold."""
    params = GaitParameters(T=0.005, z_c=0.32, preview_time=0.75)

    def multibody(c: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return c - 1.1 * params.z_c / params.g * a

    plan = plan_footsteps(6, 0.08, 0.088)
    one = WalkingPatternGenerator(plan, params).trajectory()
    two = WalkingPatternGenerator(plan, params, second_stage=True, multibody_zmp=multibody).trajectory()

    def err(tr: dict[str, np.ndarray]) -> float:
        p = tr["com"][:, :2] - 1.1 * params.z_c / params.g * tr["com_acc"][:, :2]
        return float(np.sqrt(np.mean(np.sum((p - tr["zmp_ref"]) ** 2, axis=1))))

    assert err(two) < 0.3 * err(one)


def test_second_stage_needs_multibody_zmp() -> None:
    with pytest.raises(ValueError, match="multibody_zmp"):
        WalkingPatternGenerator(plan_footsteps(2, 0.08, 0.088), second_stage=True)


def test_second_stage_on_cart_table_error_only_improves_tracking() -> None:
    """With p* equal to the cart-table ZMP, dp is the first stage's own tracking error: the
    second stage corrects it, so the combined cart-table ZMP tracks better than the first stage."""
    params = GaitParameters()
    c2 = params.gains().C[2]
    plan = plan_footsteps(4, 0.08, 0.088)
    one = WalkingPatternGenerator(plan, params).trajectory()
    two = WalkingPatternGenerator(plan, params, second_stage=True,
                                  multibody_zmp=lambda c, v, a: c + c2 * a).trajectory()
    e1, e2 = _rms(_errors(one, 0.32)), _rms(_errors(two, 0.32))
    assert e2 < 0.5 * e1
    assert np.abs(two["com"] - one["com"]).max() < 2e-3


def test_fused_update_equals_the_textbook_law() -> None:
    """The controller's one-product update equals Kajita 2003 eq. 12 written out term by term."""
    T, z_c = 0.005, 0.32
    gains = PreviewGains.design(T, z_c, 0.3)
    a, b, c = cart_table_matrices(T, z_c)
    gi, gx, gp = preview_gains(T, z_c, n_preview=gains.n_preview)
    rng = np.random.default_rng(5)
    ref = np.cumsum(rng.normal(scale=1e-3, size=400 + gains.n_preview + 1))
    pc = PreviewController(gains, (1,))
    pc.reset((), 0.01)
    x = np.array([0.01, 0.0, 0.0])
    esum = 0.0
    for k in range(400):
        w = ref[k:k + gains.n_preview + 1]
        esum += c @ x - w[0]
        u = -gi * esum - gx @ x - gp @ w[1:]
        x = a @ x + b * u
        com, vel, acc, zmp = pc.step(w[None])
        np.testing.assert_allclose([com[0], vel[0], acc[0], zmp[0]], [*x, c @ x], rtol=1e-9, atol=1e-12)
