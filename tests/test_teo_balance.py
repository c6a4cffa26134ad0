"""biped_envs/TEOBalance-v0: construction, checkers, standing, pushes, sensor kinematics and bad inputs."""

from __future__ import annotations

import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import biped_envs  # noqa: F401
from biped_envs.core import BatchCore
from biped_envs.robots.leg_ik import leg_fk
from biped_envs.robots.teo import teo_leg_geometry
from biped_envs.robots.teo import TEO_SPEC
from biped_envs.tasks.teo_balance import TEOBalanceTask

ENV_ID = "biped_envs/TEOBalance-v0"
BENIGN = ("observation space minimum value is -infinity", "observation space maximum value is infinity")
INFO_KEYS = ("zmp", "zmp_valid", "zmp_margin", "physics_error", "com", "capture_point", "capture_point_margin",
             "support_polygon", "fallen")
TERMS = ("zmp_margin", "zmp_outside", "capture_margin", "posture", "upright", "control", "alive")


def test_construction_and_spaces():
    env = gym.make(ENV_ID)
    task = env.unwrapped.task
    assert isinstance(task, TEOBalanceTask)
    assert task.model.opt.timestep == 0.002 and task.frame_skip == 10
    assert task.max_steps == 500 and abs(task.dt - 0.02) < 1e-15
    assert env.action_space.shape == (12,) and env.action_space.dtype == np.float32
    assert env.observation_space.shape == (39,) and env.observation_space.dtype == np.float64
    assert not task.pushes_enabled
    obs, info = env.reset(seed=0)
    assert obs.shape == (39,) and np.isfinite(obs).all()
    _, reward, _, _, info = env.step(task.nominal_action.astype(np.float32))
    for key in INFO_KEYS:
        assert key in info, key
    assert np.asarray(info["support_polygon"]).shape == (8, 2)
    assert [k for k in info if k.startswith("reward/")] == [f"reward/{t}" for t in TERMS]
    assert sum(info[f"reward/{t}"] for t in TERMS) == reward
    assert "trunk_tilt" not in info and 0.0 <= info["pelvis_tilt"] < 0.01
    env.close()
    # the other variants build
    for kw in ({"upper_body": "trunk_joints"}, {"upper_body": "none"}, {"actuation": "torque"}):
        e = gym.make(ENV_ID, **kw)
        e.reset(seed=1)
        e.step(e.action_space.sample())
        e.close()


def test_checkers():
    env = gym.make(ENV_ID, pushes=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env, warn=True)
    bad = [str(w.message) for w in caught if not any(b in str(w.message) for b in BENIGN)]
    assert not bad, bad
    env.close()


def _quat_to_rotation(w: float, x: float, y: float, z: float) -> np.ndarray:
    """Rotation matrix of a unit quaternion (Hamilton convention, scalar first, as MuJoCo's free-joint qpos)."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def test_sole_kinematics_match_leg_forward_kinematics():
    """The sole frames the task reads from its sensors against forward kinematics by hand: the pelvis pose
    (free-joint position and quaternion) composed with the analytic leg FK of biped_envs.robots.leg_ik from the
    joint angles and TEO's published link offsets (DM lengths.csv: l9 = 0.092, l10 = 0.330, l11 = 0.300,
    l12 = 0.123, l13 = 0.146, l16 = 0.0175 m), not from MuJoCo's kinematics."""
    task = gym.make(ENV_ID).unwrapped.task
    m = task.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for _ in range(3):
        d.qpos[:] = task.standing_qpos
        d.qpos[7:] += rng.uniform(-0.3, 0.3, m.nq - 7)
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        d.qpos[:3] += rng.normal(size=3)
        mujoco.mj_forward(m, d)
        centres, yaw = task.sole_frames(d.sensordata[None])
        pelvis_pos, pelvis_rot = d.qpos[:3].copy(), _quat_to_rotation(*d.qpos[3:7])
        for i, side in enumerate(("right", "left")):
            joints = [j for j in TEO_SPEC.joints if j.startswith(side + "_")]
            q = np.array([d.qpos[m.joint(j).qposadr[0]] for j in joints])
            pos, rot = leg_fk(teo_leg_geometry(side), q)
            sole_pos, sole_rot = pelvis_pos + pelvis_rot @ pos, pelvis_rot @ rot
            np.testing.assert_allclose(centres[0, i], sole_pos, atol=1e-9)
            heading = np.arctan2(sole_rot[1, 0], sole_rot[0, 0])
            assert abs(np.angle(np.exp(1j * (yaw[0, i] - heading)))) < 1e-9


def test_action_modes_map_onto_the_servo_targets():
    """nominal: target = nominal pose + action_scale * action (clipped to the joint range); range: the
    actuation.py mapping mid + half * action. Checked against the compiled servo's own target, -biasprm0/biasprm1."""
    nominal = gym.make(ENV_ID).unwrapped.task
    ranged = gym.make(ENV_ID, action_mode="range").unwrapped.task
    model = nominal.model
    lo, hi = model.jnt_range[model.actuator_trnid[:, 0]].T
    np.testing.assert_array_equal(nominal.nominal_action, 0.0)
    np.testing.assert_allclose(ranged.servo.target(ranged.nominal_action), nominal.nominal_targets, atol=1e-12)
    # a servo's ctrl c commands the target (gain * c + bias0) / kp (general actuator, actuation.py)
    kp = -model.actuator_biasprm[:, 1]
    target_of = lambda c: (model.actuator_gainprm[:, 0] * c + model.actuator_biasprm[:, 0]) / kp  # noqa: E731
    rng = np.random.default_rng(0)
    action = rng.uniform(-1, 1, size=(4, model.nu))
    core = BatchCore(nominal, 4)
    core.state.prev_ctrl[:] = nominal.nominal_ctrl
    nominal._max_dctrl = None  # the mapping alone (the rate limit has its own test)
    ctrl, _ = nominal.controls(action, core.state)
    expected = np.clip(nominal.nominal_targets + nominal.action_scale * action, lo, hi)
    np.testing.assert_allclose(target_of(ctrl), expected, atol=1e-12)
    ranged._max_dctrl = None
    ctrl, _ = ranged.controls(action, core.state)
    np.testing.assert_allclose(target_of(ctrl), 0.5 * (lo + hi) + 0.5 * (hi - lo) * action, atol=1e-12)
    np.testing.assert_allclose(nominal.action_for_targets(expected), np.clip(action, *(
        (np.array([lo, hi]) - nominal.nominal_targets) / nominal.action_scale)), atol=1e-12)


def test_servo_targets_are_rate_limited_by_the_joint_speed_limits():
    """A full-scale step of the action moves each servo target by at most limit * dt per control step
    (knee: 6330 rpm / 235.2 = 2.82 rad/s), flagged in info["speed_saturated"]; "off" disables it."""
    env = gym.make(ENV_ID, action_mode="range")
    task = env.unwrapped.task
    knee = task.servo.joints.index("right_knee")
    assert task.joint_speed_limits[knee] == pytest.approx(2 * np.pi * 6330 / 60 / 235.2)
    env.reset(seed=0)
    core = env.unwrapped.core
    a = task.nominal_action.astype(np.float32)
    _, _, _, _, info = env.step(a)
    assert not info["speed_saturated"]
    start = task.servo.target(core.state.prev_ctrl[0]).copy()
    a = np.ones(task.model.nu, dtype=np.float32)
    _, _, _, _, info = env.step(a)
    assert info["speed_saturated"]
    moved = task.servo.target(core.state.prev_ctrl[0]) - start
    np.testing.assert_allclose(moved, task.joint_speed_limits * task.dt, rtol=1e-9)
    free = gym.make(ENV_ID, action_mode="range", config=_config_with(joint_speed_limit="off"))
    free.reset(seed=0)
    _, _, _, _, info = free.step(a)
    assert not info["speed_saturated"]
    np.testing.assert_allclose(free.unwrapped.core.state.prev_ctrl[0], 1.0)


def _config_with(**changes):
    import yaml
    from biped_envs.config import config_path
    import tempfile, pathlib  # noqa: E401
    data = yaml.safe_load(config_path("envs/teo_balance.yaml").read_text())
    data.update(changes)
    path = pathlib.Path(tempfile.mkdtemp()) / "teo_balance.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.mark.parametrize("kind", ["zero", "small_random"])
def test_zero_and_small_random_actions_stand_10s(kind):
    """Around the nominal pose (action_mode="nominal", the default) the zero action and small random
    actions (uniform in +-0.05) hold TEO up for the whole 10 s episode without pushes."""
    env = gym.make(ENV_ID)
    task = env.unwrapped.task
    assert task.action_mode == "nominal"
    env.reset(seed=4)
    rng = np.random.default_rng(4)
    for _ in range(task.max_steps):
        a = np.zeros(task.model.nu) if kind == "zero" else rng.uniform(-0.05, 0.05, task.model.nu)
        _, _, terminated, truncated, info = env.step(a.astype(np.float32))
        assert not terminated and not info["fallen"]
    assert truncated


def test_standing_nominal_action_10s_static_zmp():
    env = gym.make(ENV_ID)
    task = env.unwrapped.task
    a = task.nominal_action.astype(np.float32)
    env.reset(seed=3)
    truncated = False
    for _ in range(task.max_steps):
        _, _, terminated, truncated, info = env.step(a)
        assert not terminated and not info["fallen"]
    assert truncated
    # static: the ZMP equals the CoM ground projection (docs/sources.md#zmp closed form with zero CoM acceleration)
    assert info["zmp_valid"]
    assert np.linalg.norm(info["zmp"] - info["com"][:2]) < 2e-3
    assert info["zmp_margin"] > 0.05 and info["capture_point_margin"] > 0.05
    assert info["support_count"] >= 4
    env.close()


def test_strong_push_causes_fall():
    env = gym.make(ENV_ID, pushes=True, push_impulse=120.0, episode_seconds=5.0)
    task = env.unwrapped.task
    a = task.nominal_action.astype(np.float32)
    env.reset(seed=0)
    fell = False
    pushed = False
    for _ in range(task.max_steps):
        _, _, terminated, truncated, info = env.step(a)
        pushed |= bool(np.any(env.unwrapped.core.sim.xfrc[0, task.push_body] != 0.0))
        if terminated:
            fell = bool(info["fallen"])
            break
    assert pushed and fell
    env.close()


@pytest.mark.parametrize("kwargs, match", [
    ({"upper_body": "arms"}, "upper_body"),
    ({"actuation": "velocity"}, "actuation"),
    ({"push_impulse": -1.0}, "push_impulse"),
    ({"push_impulse": [5.0, 2.0]}, "push_impulse"),
    ({"push_impulse": [-1.0, 2.0]}, "push_impulse"),
    ({"push_impulse": [1.0, 2.0, 3.0]}, "push_impulse"),
    ({"episode_seconds": 0.0}, "episode_seconds"),
])
def test_bad_inputs(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TEOBalanceTask(**kwargs)


def test_unknown_kwarg_and_config_key(tmp_path):
    with pytest.raises(TypeError, match="bogus"):
        TEOBalanceTask(bogus=1)
    cfg = tmp_path / "bad.yaml"
    from importlib import resources
    text = resources.files("biped_envs.configs").joinpath("envs/teo_balance.yaml").read_text()
    cfg.write_text(text + "wibble: 3\n")
    with pytest.raises(ValueError, match="wibble"):
        TEOBalanceTask(config=str(cfg))


def test_push_impulse_override():
    t = TEOBalanceTask(pushes=True, push_impulse=[3.0, 4.0])
    assert t.settings.push.impulse == (3.0, 4.0) and t.push_body == t.model.body("pelvis").id
    assert TEOBalanceTask(push_impulse=7).settings.push.impulse == (7.0, 7.0)


def test_vector_matches_single_with_pushes_and_falls(tmp_path):
    """Row i of the native vector env is the single env seeded seed + i, bit for bit, through
    pushes, falls and (NEXT_STEP) autoresets."""
    from importlib import resources
    import yaml
    data = yaml.safe_load(resources.files("biped_envs.configs").joinpath("envs/teo_balance.yaml").read_text())
    data["push"].update(interval=[0.05, 0.3], duration=0.05)
    cfg = tmp_path / "pushes.yaml"
    cfg.write_text(yaml.safe_dump(data))
    kw = dict(pushes=True, push_impulse=[20.0, 90.0], episode_seconds=1.0, config=str(cfg))
    n, seed = 3, 5
    venv = gym.make_vec(ENV_ID, num_envs=n, **kw)
    envs = [gym.make(ENV_ID, **kw) for _ in range(n)]
    vo, _ = venv.reset(seed=seed)
    for i, e in enumerate(envs):
        np.testing.assert_array_equal(vo[i], e.reset(seed=seed + i)[0])
    rng = np.random.default_rng(0)
    nominal = envs[0].unwrapped.task.nominal_action
    pending = np.zeros(n, dtype=bool)
    ends = [[] for _ in range(n)]
    for step in range(120):
        a = np.clip(nominal + 0.05 * rng.standard_normal((n, 12)), -1, 1).astype(np.float32)
        vo, vr, vt, vtr, vi = venv.step(a)
        for i, e in enumerate(envs):
            if pending[i]:
                np.testing.assert_array_equal(vo[i], e.reset()[0])
                pending[i] = False
                continue
            o, r, t, tr, info = e.step(a[i])
            np.testing.assert_array_equal(vo[i], o)
            assert vr[i] == r and vt[i] == t and vtr[i] == tr, (step, i)
            for key, value in info.items():
                assert np.array_equal(np.asarray(vi[key][i]), np.asarray(value)), (step, i, key)
            if t or tr:
                pending[i] = True
                ends[i].append((step, bool(t)))
    assert all(len(e) >= 1 for e in ends) and any(t for e in ends for _, t in e), ends
    assert len({tuple(e) for e in ends}) > 1, ends
    venv.close()
    for e in envs:
        e.close()


@pytest.mark.parametrize("duration", [0.05, 0.1, 0.013])
def test_push_delivers_its_exact_impulse(duration):
    """A push of impulse J lasting T delivers J = sum F_k dt also when T is not a multiple of dt = 0.02 s
    (the last, partial step carries the force scaled by its fraction inside the push)."""
    cfg = _config_with(push={"body": "pelvis", "impulse": [3.5, 8.5], "duration": duration,
                             "interval": [2.0, 4.0], "directions": [0.0, 360.0]})
    env = gym.make(ENV_ID, config=cfg, push_schedule=[[0.1, 3.0, -4.0]], episode_seconds=0.5)
    task = env.unwrapped.task
    env.reset(seed=0)
    total, steps = np.zeros(3), 0
    for _ in range(20):
        env.step(task.nominal_action.astype(np.float32))
        f = env.unwrapped.core.sim.xfrc[0, task.push_body, :3]
        total += f * task.dt
        steps += bool(np.any(f))
    np.testing.assert_allclose(total, [3.0, -4.0, 0.0], atol=1e-12)
    assert steps == int(np.ceil(duration / task.dt - 1e-9))


def test_evaluate_reads_the_state_without_writing_it():
    """evaluate is a pure read of the episode state: twice on the same inputs gives the same bits and
    leaves every state array as it was (the core records prev_action after it)."""
    env = gym.make(ENV_ID, pushes=True)
    env.reset(seed=1)
    core = env.unwrapped.core
    task = core.task
    rng = np.random.default_rng(1)
    for _ in range(5):
        env.step(rng.uniform(-0.05, 0.05, task.model.nu).astype(np.float32))
    st = core.state
    before = {k: np.copy(getattr(st, k)) for k in ("step", "prev_action", "prev_ctrl")}
    push_before = {k: np.copy(v) for k, v in vars(st.push).items()}
    action = rng.uniform(-1, 1, (1, task.model.nu))
    ref = task.reference(st, core.time())
    r1, _, i1 = task.evaluate(core.sim.sensordata, action, ref, st)
    r2, _, i2 = task.evaluate(core.sim.sensordata, action, ref, st)
    assert r1.tobytes() == r2.tobytes() and i1["reward/control"].tobytes() == i2["reward/control"].tobytes()
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(st, k), v)
    for k, v in push_before.items():
        np.testing.assert_array_equal(getattr(st.push, k), v)
    # the previous action the core recorded is the last clipped action
    a = rng.uniform(-2, 2, task.model.nu).astype(np.float32)
    env.step(a)
    np.testing.assert_array_equal(st.prev_action[0], np.clip(a.astype(np.float64), -1, 1))


def test_pelvis_tilt_is_the_pelvis_angle_from_the_vertical():
    """info["pelvis_tilt"] of a pose with the root tilted by 12 deg about an axis in the floor plane is 12 deg."""
    task = TEOBalanceTask()
    core = BatchCore(task, 1)
    model = task.model
    data = mujoco.MjData(model)
    data.qpos[:] = task.standing_qpos
    root = model.jnt_qposadr[model.joint("root").id]
    angle, axis = np.radians(12.0), np.array([0.6, 0.8, 0.0])
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, axis, angle)
    data.qpos[root + 3:root + 7] = quat
    mujoco.mj_forward(model, data)
    sensordata = data.sensordata[None].copy()
    _, _, info = task.evaluate(sensordata, np.zeros((1, model.nu)), None, core.state)
    assert info["pelvis_tilt"][0] == pytest.approx(angle, abs=1e-12)
