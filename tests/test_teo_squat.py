"""TEOSquat-v0 (TEO bends its knees twice in 8 s, thesis §6.4.1) and the ``squat`` controller.

Checked by what they do: the reference (two min-jerk bends, consistent derivatives, in the
observation), the depth limit from the leg IK (ankle pitch), the whole-body IK pose (CoM on the
target, soles at their standing poses), bad input, and the controller tracking the CoM height with
the ZMP inside the support polygon over full 8 s episodes. The suite-wide env checks (check_env,
determinism, single vs vector, pickling) run over this id in tests/test_envs.py.
"""

from __future__ import annotations

import json
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.config import ConfigError
from biped_envs.tasks.teo_squat import knee_bend_reference, reachable_depth, squat_kinematics

ENV = "biped_envs/TEOSquat-v0"


@pytest.fixture(scope="module")
def env():
    e = gym.make(ENV)
    yield e
    e.close()


# ------------------------------------------------------------------------------ reference
def test_reference_bends_twice_in_8_s(env):
    task = env.unwrapped.task
    assert task.max_steps * task.dt == pytest.approx(8.0)
    t = np.arange(0, task.max_steps + 1) * task.dt
    h, hd, hdd = task.reference(None, t)
    h0, d = task.com_height0, task.depth
    assert h[0] == h0 and h[-1] == pytest.approx(h0, abs=1e-12)
    assert h.min() == pytest.approx(h0 - d, abs=1e-12) and h.max() == pytest.approx(h0, abs=1e-12)
    down = (h < h0 - 0.5 * d).astype(int)
    assert np.count_nonzero(np.diff(down) == 1) == 2, "two bends"
    assert task.squat.end <= 8.0
    # derivatives consistent with the height (central differences on a fine grid)
    tf = np.linspace(0.0, 8.0, 80001)
    hf, hdf, hddf = task.reference(None, tf)
    step = tf[1] - tf[0]
    np.testing.assert_allclose(np.gradient(hf, step)[1:-1], hdf[1:-1], atol=1e-6)
    np.testing.assert_allclose(np.gradient(hdf, step)[1:-1], hddf[1:-1], atol=1e-3)
    # min-jerk peak rate 1.875 d / T
    assert np.abs(hdf).max() == pytest.approx(1.875 * d / task.squat.transition, rel=1e-4)


def test_reference_batch_invariant():
    times = np.array([0.2, 2.1, 4.0, 5.9])
    t = np.linspace(0, 8, 401)
    full = knee_bend_reference(t, 0.85, 0.02, times, 1.6)
    for i in (0, 37, 400):
        single = knee_bend_reference(t[i:i + 1], 0.85, 0.02, times, 1.6)
        for a, b in zip(full, single):
            assert a[i].tobytes() == b[0].tobytes()


def test_observation_and_info(env):
    task = env.unwrapped.task
    nj = task.njoints
    assert env.observation_space.shape == (2 * nj + 18,)
    obs, info = env.reset(seed=0)
    h, hd, hdd = task.reference(None, np.array([0.0]))
    ref = task.obs_layout["reference"]
    np.testing.assert_array_equal(obs[ref], [h[0], hd[0], hdd[0]])
    for _ in range(20):
        obs, reward, term, trunc, info = env.step(task.nominal_action.astype(np.float32))
    t = 20 * task.dt
    h, hd, hdd = task.reference(None, np.array([t]))
    np.testing.assert_array_equal(obs[ref], [h[0], hd[0], hdd[0]])
    for key in ("zmp", "zmp_valid", "zmp_margin", "physics_error", "com", "capture_point",
                "capture_point_margin", "support_polygon", "fallen", "com_reference", "com_error"):
        assert key in info, key
    np.testing.assert_allclose(info["com_error"], info["com"] - info["com_reference"], atol=1e-15)
    assert info["com_reference"][2] == pytest.approx(h[0], abs=1e-3)  # soles on z = 0 (contact: ~0.5 mm in)
    # the CoM block of the observation minus the constant target offset is the CoM error
    com_rel = obs[task.obs_layout["com"]]
    np.testing.assert_allclose(com_rel - np.r_[task.com_target_offset, h[0]], info["com_error"], atol=1e-9)
    terms = [k for k in info if k.startswith("reward/")]
    assert terms[-1] == "reward/com_tracking" and sum(info[k] for k in terms) == reward
    assert info["reward/posture"] == 0.0  # weight 0 in the squat config


# ------------------------------------------------------------------------------ kinematics / depth
def test_depth_limit_is_the_ankle_pitch():
    depth, joint, limit = reachable_depth("rigid", "ankles", 1.0)
    assert 0.025 < depth < 0.035 and joint.endswith("ankle_pitch")
    assert math.degrees(limit) == pytest.approx(-23.1, abs=1e-9)
    kin = squat_kinematics("rigid", "ankles")
    _, q = kin.solve(kin.h0 - depth)
    i = kin.joint_names.index(joint)
    assert math.degrees(q[i]) == pytest.approx(-23.1 + 1.0, abs=1e-3)  # at the limit less the margin
    assert reachable_depth("rigid", "ankles", 0.0)[0] > depth
    # holding the CoM over the sole centres leans the shanks forward from the start: shallower
    assert reachable_depth("rigid", "sole_centres", 1.0)[0] < 0.6 * depth


def test_ik_pose_puts_com_on_target_with_soles_fixed():
    kin = squat_kinematics("rigid", "ankles")
    model, data = kin.model, mujoco.MjData(kin.model)
    for h in (kin.h0, kin.h0 - 0.015, kin.h0 - 0.03):
        p, q = kin.solve(h)
        com, _ = kin.com(p)
        np.testing.assert_allclose(com, [0.0, 0.0, h], atol=1e-9)
        # independent check: full MuJoCo kinematics of that qpos, soles where they stood
        data.qpos[:] = kin.standing_qpos
        data.qpos[:3] = p
        for side, off in zip(("right", "left"), (0, 6)):
            for k, kind in enumerate(("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")):
                data.qpos[model.jnt_qposadr[model.joint(f"{side}_{kind}").id]] = q[off + k]
        mujoco.mj_kinematics(model, data)
        for side, (fp, fr) in zip(("right", "left"), kin.feet):
            np.testing.assert_allclose(data.site(f"{side}_sole").xpos, fp, atol=1e-9)
            np.testing.assert_allclose(data.site(f"{side}_sole").xmat.reshape(3, 3), fr, atol=1e-9)


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("depth,match", [
    (0.0, r"depth=0.0 must be finite and > 0"),
    (-0.01, r"depth=-0.01 must be finite and > 0"),
    (float("nan"), r"depth=nan must be finite"),
    (0.05, r"depth=0.05 m is deeper than the joint limits allow"),
    (1.0, r"depth=1.0 m is deeper than the joint limits allow"),
    ("deep", r"depth='deep' must be a real number"),
    ([0.02], r"depth=\[0.02\] must be a real number"),
    (True, r"depth=True must be a real number"),
])
def test_bad_depth(depth, match):
    exc = TypeError if "real number" in match else ValueError
    with pytest.raises(exc, match=match) as err:
        gym.make(ENV, depth=depth)
    assert not isinstance(err.value, TypeError if exc is ValueError else ValueError)
    text = str(err.value)
    assert "right_ankle_pitch reaches its soft limit -23.1 deg" in text and "depth <= 0.03" in text
    with pytest.raises(exc, match=match):
        gym.make_vec(ENV, num_envs=2, depth=depth)


def test_depth_kwarg_and_limit_accepted():
    limit = reachable_depth("rigid", "ankles", 1.0)[0]
    e = gym.make(ENV, depth=limit)
    assert e.unwrapped.task.depth == limit and e.unwrapped.task.max_depth == limit
    e.close()
    e = gym.make(ENV, depth=0.01)
    t = np.linspace(0, 8, 801)
    h, _, _ = e.unwrapped.task.reference(None, t)
    assert h.min() == pytest.approx(e.unwrapped.task.com_height0 - 0.01, abs=1e-12)
    e.close()


def test_unknown_kwarg_names_the_env():
    with pytest.raises(TypeError, match=r"TEOSquat-v0: unknown argument\(s\) deep; allowed: .*depth"):
        gym.make(ENV, deep=0.1)


def test_config_errors(tmp_path):
    import yaml

    from biped_envs.config import load_yaml
    base = load_yaml("envs/teo_squat.yaml")

    def write(data, name):
        path = tmp_path / name
        path.write_text(yaml.safe_dump(data))
        return str(path)

    no_squat = {k: v for k, v in base.items() if k != "squat"}
    with pytest.raises(ConfigError, match="squat must be a mapping"):
        gym.make(ENV, config=write(no_squat, "a.yaml"))
    bad = json.loads(json.dumps(base))
    bad["squat"]["wobble"] = 1
    with pytest.raises(ConfigError, match=r"squat: unknown key\(s\) wobble"):
        gym.make(ENV, config=write(bad, "b.yaml"))
    bad = json.loads(json.dumps(base))
    del bad["reward_weights"]["com_tracking"]
    with pytest.raises(ConfigError, match=r"c.yaml: reward_weights has .*missing \['com_tracking'\]"):
        gym.make(ENV, config=write(bad, "c.yaml"))
    bad = json.loads(json.dumps(base))
    bad["reward_weights"]["frobnicate"] = 1.0
    with pytest.raises(ConfigError, match=r"c?d.yaml: reward_weights has unknown \['frobnicate'\]"):
        gym.make(ENV, config=write(bad, "d.yaml"))
    bad = json.loads(json.dumps(base))
    bad["squat"]["com_over"] = "toes"
    with pytest.raises(ConfigError, match=r"squat.com_over='toes' is not allowed"):
        gym.make(ENV, config=write(bad, "e.yaml"))
    ok = json.loads(json.dumps(base))
    ok["squat"]["com_over"] = "sole_centres"
    ok["squat"]["depth"] = 0.01
    e = gym.make(ENV, config=write(ok, "f.yaml"))
    np.testing.assert_allclose(e.unwrapped.task.com_target_offset, [0.0, 0.0])
    e.close()


# ------------------------------------------------------------------------------ controller
def run_squat(num_envs: int, seed: int, **env_kwargs):
    from agents.registry import make_policy

    venv = gym.make_vec(ENV, num_envs=num_envs, **env_kwargs)
    task = venv.unwrapped.task
    policy = make_policy("squat", venv)
    obs, _ = venv.reset(seed=seed)
    state, start = None, np.ones(num_envs, bool)
    rec = {"err": [], "margin": [], "com": [], "knee": [], "valid": []}
    fell = np.zeros(num_envs, bool)
    for _ in range(task.max_steps):
        action, state = policy.predict(obs, state, start)
        start[:] = False
        obs, _, term, trunc, info = venv.step(action)
        fell |= term
        rec["err"].append(info["com_error"])
        rec["margin"].append(info["zmp_margin"])
        rec["valid"].append(info["zmp_valid"])
        rec["com"].append(info["com"][:, 2])
        rec["knee"].append(obs[:, task.obs_layout["q"]][:, task.joints.index("right_knee")])
    assert trunc.all() and not term.any()
    venv.close()
    return task, fell, {k: np.array(v) for k, v in rec.items()}


def test_squat_controller_tracks_with_zmp_inside():
    """8 s, 4 seeded episodes: CoM height RMS (mm) and min ZMP margin (mm) reported and bounded."""
    task, fell, r = run_squat(4, seed=0)
    rms = 1000 * np.sqrt(np.mean(r["err"][:, :, 2] ** 2, axis=0))
    worst = 1000 * np.abs(r["err"][:, :, 2]).max(axis=0)
    margin = 1000 * r["margin"].min(axis=0)
    print(f"\nsquat: CoM height RMS {np.round(rms, 3)} mm, max {np.round(worst, 3)} mm, "
          f"min ZMP margin {np.round(margin, 1)} mm")
    assert not fell.any()
    assert r["valid"].all()
    assert np.all(rms < 5.0) and np.all(worst < 10.0)
    assert np.all(margin > 20.0)
    # the bend really happens: the CoM goes down by the depth, the knees flex twice by > 15 deg
    drop = r["com"][0] - r["com"].min(axis=0)
    np.testing.assert_allclose(drop, task.depth, atol=0.003)
    knee = np.degrees(r["knee"])
    assert np.all(np.ptp(knee, axis=0) > 15.0)
    bent = (knee > knee.min(axis=0) + 0.5 * np.ptp(knee, axis=0)).astype(int)
    assert np.all(np.count_nonzero(np.diff(bent, axis=0) == 1, axis=0) == 2), "two knee bends per episode"
    # horizontal CoM held over the target (after the reset transient)
    assert np.abs(1000 * r["err"][25:, :, :2]).max() < 5.0


def test_squat_controller_at_the_depth_limit():
    limit = reachable_depth("rigid", "ankles", 1.0)[0]
    _, fell, r = run_squat(1, seed=3, depth=limit)
    assert not fell.any()
    assert 1000 * np.sqrt(np.mean(r["err"][:, 0, 2] ** 2)) < 5.0
    assert r["margin"].min() > 0.02


def test_squat_policy_rejects_other_envs_and_bad_gains():
    from agents.registry import make_policy

    with pytest.raises(ValueError, match="supports biped_envs/TEOSquat-v0"):
        make_policy("squat", gym.make("biped_envs/TEOBalance-v0"))
    with pytest.raises(ValueError, match="actuation='position'"):
        make_policy("squat", gym.make(ENV, actuation="torque"))
    with pytest.raises(TypeError, match=r"unknown argument\(s\) kp"):
        make_policy("squat", gym.make(ENV), kp=1.0)
    with pytest.raises(ValueError, match=r"squat com_ki=-1.0 must be >= 0"):
        make_policy("squat", gym.make(ENV), com_ki=[-1.0, 0.0, 0.0])


def test_squat_policy_batch_rows_match_single():
    from agents.registry import make_policy

    env = gym.make(ENV)
    policy = make_policy("squat", env)
    obs = np.stack([env.reset(seed=s)[0] for s in (0, 1, 2)])
    batch, _ = policy.predict(obs, None, np.ones(3, bool))
    for i in range(3):
        single, _ = policy.predict(obs[i], None, np.ones(1, bool))
        np.testing.assert_allclose(batch[i], single, atol=1e-6)
    env.close()


@pytest.mark.slow  # the full 8 s experiment with figures; default tier: test_squat_controller_tracks_with_zmp_inside
def test_reproduce_thesis_teo_squat(tmp_path):
    from agents.experiments.reproduce import EXPERIMENTS

    fn, _ = EXPERIMENTS["thesis-teo-squat"]
    report = fn(tmp_path, progress=False)
    assert report.name == "report.md" and report.is_file()
    res = json.loads((tmp_path / "results.json").read_text())
    m = res["metrics"]
    for key in ("com_rms_mm", "com_max_mm", "zmp_margin_min_mm", "fell", "joint_ranges_deg"):
        assert key in m
    assert m["com_rms_mm"] < 5.0 and m["zmp_margin_min_mm"] > 0 and not m["fell"]
    assert m["joint_ranges_deg"]["right_knee"]["range_deg"] > 15.0
    for fig in res["figures"]:
        assert (tmp_path / fig).stat().st_size > 10_000


def test_squat_survives_a_push_at_the_bottom_of_a_bend():
    """TEOBalance's kwargs pass through: a deterministic 5 N s backward push (the weaker direction,
    heel 70 mm behind the ankles) at the bottom of the first bend; no fall, ZMP still inside."""
    _, fell, r = run_squat(1, seed=0, push_schedule=[[1.8, -5.0, 0.0]])
    assert not fell.any()
    assert r["margin"].min() > 0.0
    assert 1000 * np.sqrt(np.mean(r["err"][:, 0, 2] ** 2)) < 5.0
