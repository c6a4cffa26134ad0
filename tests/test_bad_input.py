"""Bad input fails early and clearly: the error names the parameter and what is allowed.

Construction: unknown kwargs, wrong types, non-positive masses / lengths, unknown choices;
stepping: NaN / inf actions, actions of the wrong shape (single and vector); config files:
missing, malformed, unknown keys, missing reward weights, bad push / reference settings.

Note: ``gymnasium.make`` re-raises a ``TypeError`` of the env creator with the kwargs appended
to the message, so the matches below use the package's own phrasing ("mass='heavy' must be
...") rather than the bare parameter name, which the appended kwargs would always contain.
"""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest

import biped_envs
from biped_envs.config import ConfigError

ALL_IDS = list(biped_envs.ENV_IDS)
ANKLE = "biped_envs/AnklePrototype-v0"
DIP = "biped_envs/DoublePendulum-v0"
ANKLE_CFG = "envs/ankle_prototype.yaml"
DIP_CFG = "envs/double_pendulum.yaml"


# =========================================================================== construction
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_unknown_kwarg_lists_allowed(env_id):
    with pytest.raises(TypeError, match=r"unknown argument\(s\) frobnicate; allowed: .*episode_seconds"):
        gym.make(env_id, frobnicate=1)
    with pytest.raises(TypeError, match=r"unknown argument\(s\) frobnicate; allowed: "):
        gym.make_vec(env_id, num_envs=2, frobnicate=1)


def test_unknown_kwarg_names_platform_parameters():
    with pytest.raises(TypeError, match=r"unknown argument\(s\) m1; allowed: .*length.*mass"):
        gym.make(ANKLE, m1=50.0)
    with pytest.raises(TypeError, match=r"unknown argument\(s\) mass; allowed: .*l1, l2, m1, m2"):
        gym.make(DIP, mass=10.0)  # the double pendulum's masses are m1, m2


@pytest.mark.parametrize("env_id,kwargs,match", [
    (ANKLE, {"mass": "heavy"}, r"mass='heavy' must be a real number"),
    (ANKLE, {"length": None}, r"length=None must be a real number"),
    (ANKLE, {"friction": [0.1]}, r"friction=\[0.1\] must be a real number"),
    (ANKLE, {"gravity": True}, r"gravity=True must be a real number"),
    (DIP, {"m1": "50"}, r"m1='50' must be a real number"),
    (DIP, {"l2": 1j}, r"l2=1j must be a real number"),
    (ANKLE, {"pushes": "yes"}, r"pushes='yes' must be a bool"),
    (ANKLE, {"episode_seconds": "long"}, r"episode_seconds='long' must be a real number"),
    (ANKLE, {"config": 3}, r"config=3 must be a path string"),
])
def test_wrong_types(env_id, kwargs, match):
    with pytest.raises(TypeError, match=match):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id,kwargs,match", [
    (ANKLE, {"mass": -1.0}, r"mass=-1.0 must be > 0"),
    (ANKLE, {"mass": 0}, r"mass=0.0 must be > 0"),
    (ANKLE, {"length": -0.5}, r"length=-0.5 must be > 0"),
    (ANKLE, {"mass": float("nan")}, r"mass=nan must be finite"),
    (ANKLE, {"length": float("inf")}, r"length=inf must be finite"),
    (ANKLE, {"friction": -0.1}, r"friction=-0.1 must be >= 0"),
    (ANKLE, {"gravity": -9.8}, r"gravity=-9.8 must be > 0"),
    (ANKLE, {"pitch_torque_limit": 0.0}, r"pitch_torque_limit=0.0 must be > 0"),
    (ANKLE, {"servo_kp": -1.0}, r"servo_kp=-1.0 must be > 0"),
    (DIP, {"m1": -50.0}, r"m1=-50.0 must be > 0"),
    (DIP, {"m2": 0.0}, r"m2=0.0 must be > 0"),
    (DIP, {"l1": 0.0}, r"l1=0.0 must be > 0"),
    (DIP, {"l2": -0.2}, r"l2=-0.2 must be > 0"),
    (DIP, {"friction": -1.0}, r"friction=-1.0 must be >= 0"),
    (DIP, {"hip_torque_limit": -300.0}, r"hip_torque_limit=-300.0 must be > 0"),
    (ANKLE, {"episode_seconds": 0.0}, r"episode_seconds=0.0 must be > 0"),
    (ANKLE, {"reset_noise_deg": -1.0}, r"reset_noise_deg=-1.0 must be >= 0"),
])
def test_out_of_range_values(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id,kwargs,match", [
    (ANKLE, {"task": "walk"}, r"task='walk' is not allowed; choose one of 'track', 'balance'"),
    (DIP, {"task": "squat"}, r"task='squat' is not allowed; choose one of 'track', 'balance'"),
    (ANKLE, {"reference": "zigzag"}, r"reference='zigzag' is not allowed; choose one of .*'thesis_steps'"),
    (ANKLE, {"reference": "thesis_smooth"}, r"reference='thesis_smooth' is not allowed; choose one of "
                                            r"'thesis_steps', 'min_jerk', 'random'"),
    (DIP, {"reference": "sine"}, r"reference='sine' is not allowed; choose one of .*'thesis_smooth'"),
    (ANKLE, {"base": "wall"}, r"base='wall' is not allowed; choose one of 'fixed', 'foot'"),
    (ANKLE, {"actuation": "velocity"}, r"actuation='velocity' is not allowed; choose one of 'torque', 'position'"),
    (DIP, {"actuation": "pwm"}, r"actuation='pwm' is not allowed; choose one of 'torque', 'position'"),
    (ANKLE, {"render_mode": "video"}, r"render_mode='video' is not allowed; choose None or one of"),
])
def test_unknown_choices(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("kwargs,exc,match", [
    ({"num_envs": 0}, ValueError, r"num_envs=0 must be >= 1"),
    ({"num_envs": 2.0}, TypeError, r"num_envs=2.0 must be an integer"),
    ({"num_envs": 2, "autoreset_mode": "whenever"}, ValueError, r"autoreset_mode='whenever' is not allowed; choose"),
    ({"num_envs": 2, "mass": -3.0}, ValueError, r"mass=-3.0 must be > 0"),
])
def test_bad_vector_construction(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        gym.make_vec(ANKLE, **kwargs)


# ================================================================================ actions
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_non_finite_action_single(env_id, bad):
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[-1] = bad
    last = action.size - 1
    with pytest.raises(ValueError, match=rf"action contains NaN or inf .*component {last}:.*must be finite"):
        env.step(action)
    # the failed call changed nothing: the env still steps
    obs, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    assert np.isfinite(obs).all()
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_non_finite_action_vector_names_row(env_id):
    venv = gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=0)
    action = np.zeros(venv.action_space.shape, dtype=np.float32)
    action[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"action contains NaN or inf \(env 2, component 0: nan\)"):
        venv.step(action)
    venv.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_wrong_action_shape_single(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    nu = env.action_space.shape[0]
    for shape in [(nu + 1,), (1, nu), (), (nu, 1)]:
        with pytest.raises(ValueError, match=re.escape(f"action has shape {shape}; expected ({nu},)")):
            env.step(np.zeros(shape, dtype=np.float32))
    with pytest.raises(TypeError, match=r"action dtype <U1 is not a real number type"):
        env.step(np.array(["a"] * nu))
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_wrong_action_shape_vector(env_id):
    n = 3
    venv = gym.make_vec(env_id, num_envs=n)
    venv.reset(seed=0)
    nu = venv.single_action_space.shape[0]
    for shape in [(nu,), (n,), (n - 1, nu), (n, nu + 1), (n * nu,)]:
        with pytest.raises(ValueError, match=re.escape(f"action has shape {shape}; expected ({n}, {nu})")):
            venv.step(np.zeros(shape, dtype=np.float32))
    venv.close()


# ================================================================================ configs
def test_missing_config_file():
    with pytest.raises(ConfigError, match=r"config file 'nope.yaml' not found"):
        gym.make(ANKLE, config="nope.yaml")


def test_config_not_valid_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("timestep: 0.002\nreward_weights: {tracking: 1.0\n  bad: [\n")
    with pytest.raises(ConfigError, match=r"(?s)broken\.yaml.*is not valid YAML"):
        gym.make(ANKLE, config=str(path))


def test_config_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match=r"list\.yaml' must hold a mapping, got list"):
        gym.make(ANKLE, config=str(path))


@pytest.mark.parametrize("changes,match", [
    ({"frobnicate": 1}, r"bad\.yaml: unknown key\(s\) frobnicate; allowed: .*timestep"),
    ({"reference": {"bogus": 1}}, r"bad\.yaml:reference: .*unknown key\(s\) bogus; allowed: .*period"),
    ({"push": {"strength": 1}}, r"bad\.yaml:push: .*unknown key\(s\) strength; allowed: .*impulse"),
    ({"reward_weights": {"speed": 1.0}}, r"bad\.yaml: reward_weights has unknown \['speed'\]"),
    ({"reward_scales": {"width": 1.0}}, r"bad\.yaml: reward_scales has unknown \['width'\]"),
])
def test_config_unknown_keys(pendulum_config, changes, match):
    path = pendulum_config(ANKLE_CFG, changes, filename="bad.yaml")
    with pytest.raises(ConfigError, match=match):
        gym.make(ANKLE, config=path)


@pytest.mark.parametrize("env_id,cfg", [(ANKLE, ANKLE_CFG), (DIP, DIP_CFG)])
@pytest.mark.parametrize("term", ["tracking", "alive", "zmp_outside"])
def test_config_missing_reward_weight(pendulum_config, env_id, cfg, term):
    path = pendulum_config(cfg, drop=(f"reward_weights.{term}",), filename="bad.yaml")
    with pytest.raises(ConfigError, match=rf"bad\.yaml: reward_weights has .*missing \['{term}'\]"):
        gym.make(env_id, config=path)


@pytest.mark.parametrize("changes,drop,match", [
    ({}, ("reward_weights",), r"bad\.yaml: reward_weights must be a mapping with keys tracking"),
    ({"reward_weights": {"alive": "lots"}}, (), r"bad\.yaml: reward_weights\.alive='lots' must be a number"),
    ({}, ("reward_scales.zmp_margin",), r"bad\.yaml: reward_scales has .*missing \['zmp_margin'\]"),
    ({"timestep": "fast"}, (), r"bad\.yaml: timestep='fast' must be a real number"),
    ({"reference": {"period": "x"}}, (), r"bad\.yaml:reference: .*period='x' must be a real number"),
])
def test_config_bad_values(pendulum_config, changes, drop, match):
    path = pendulum_config(ANKLE_CFG, changes, drop=drop, filename="bad.yaml")
    with pytest.raises(ConfigError, match=match):
        gym.make(ANKLE, config=path)


@pytest.mark.parametrize("changes,match", [
    ({"timestep": -0.001}, r"bad\.yaml.*timestep=-0.001 must be > 0"),
    ({"frame_skip": 0}, r"bad\.yaml.*frame_skip=0 must be >= 1"),
    ({"frame_skip": 2.5}, r"bad\.yaml.*frame_skip=2.5 must be an integer"),
    ({"episode_seconds": -1.0}, r"bad\.yaml.*episode_seconds=-1.0 must be > 0"),
])
def test_config_out_of_range_top_level_is_config_error(pendulum_config, changes, match):
    """Validation of top-level settings must be reported as a ConfigError naming the file,
    like every other config problem."""
    path = pendulum_config(ANKLE_CFG, changes, filename="bad.yaml")
    with pytest.raises(ConfigError, match=match):
        gym.make(ANKLE, config=path)


@pytest.mark.parametrize("push,match", [
    ({"impulse": [6.0, 2.0]}, r"bad\.yaml:push: push impulse=\[6.0, 2.0\] must have low <= high"),
    ({"impulse": [-1.0, 2.0]}, r"bad\.yaml:push: push impulse low=-1.0 must be >= 0"),
    ({"impulse": ["a", "b"]}, r"bad\.yaml:push: push impulse=.* must be a \[low, high\] pair of numbers"),
    ({"interval": [1.0, 2.0, 3.0]}, r"bad\.yaml:push: push interval=.* must be a \[low, high\] pair"),
    ({"interval": [0.0, 1.0]}, r"bad\.yaml:push: push interval low=0.0 must be > 0"),
    ({"directions": [90.0, 0.0]}, r"bad\.yaml:push: push directions=\[90.0, 0.0\] must have low <= high"),
    ({"duration": -0.1}, r"bad\.yaml:push: push duration=-0.1 must be > 0"),
    ({"duration": 0}, r"bad\.yaml:push: push duration=0.0 must be > 0"),
    ({"interval": 2.0}, r"bad\.yaml:push: .*interval"),  # a scalar where a pair belongs
])
def test_config_bad_push_settings(pendulum_config, push, match):
    path = pendulum_config(ANKLE_CFG, {"push": push}, filename="bad.yaml")
    with pytest.raises(ConfigError, match=match):
        gym.make(ANKLE, config=path, task="balance")


def test_config_push_not_a_mapping(pendulum_config):
    path = pendulum_config(ANKLE_CFG, {"push": [1, 2]}, filename="bad.yaml")
    with pytest.raises(ConfigError, match=r"bad\.yaml: push must be a mapping"):
        gym.make(ANKLE, config=path)


@pytest.mark.parametrize("env_id,cfg", [(ANKLE, ANKLE_CFG), (DIP, DIP_CFG)])
def test_config_unknown_push_body(pendulum_config, env_id, cfg):
    """A push body that is not in the model: a ConfigError naming the file and push.body
    (not MuJoCo's bare KeyError)."""
    path = pendulum_config(cfg, {"push": {"body": "nobody"}}, filename="bad.yaml")
    with pytest.raises(ConfigError, match=r"(?s)bad\.yaml.*body.*nobody"):
        gym.make(env_id, config=path, task="balance")


@pytest.mark.parametrize("reference,kwargs,match", [
    ({"random_count": 0}, {"reference": "random"}, r"bad\.yaml.*random_count=0 must be >= 1"),
    ({"motor_bandwidth": -6.0}, {}, r"bad\.yaml.*motor_bandwidth=-6.0 must be > 0"),
    ({"min_jerk_duration": 0.0}, {"reference": "min_jerk"}, r"bad\.yaml.*min_jerk_duration=0.0 must be > 0"),
])
def test_config_bad_reference_settings(pendulum_config, reference, kwargs, match):
    """Reference settings that cannot work (a division by zero at reset, an exponentially
    growing 'motor model') must be rejected when the config is loaded."""
    path = pendulum_config(ANKLE_CFG, {"reference": reference}, filename="bad.yaml")
    with pytest.raises(ConfigError, match=match):
        env = gym.make(ANKLE, config=path, **kwargs)
        env.reset(seed=0)
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))


def test_check_int_accepts_numpy_integers_only():
    from biped_envs.validation import check_int
    for value in (np.int64(3), np.int32(3), np.uint8(3), 3):
        out = check_int("n", value, low=1)
        assert out == 3 and type(out) is int
    for value in (np.float64(3.0), 3.0, True, np.bool_(True), "3"):
        with pytest.raises(TypeError, match="must be an integer"):
            check_int("n", value)
    with pytest.raises(ValueError, match=r"n=0 must be >= 1"):
        check_int("n", np.int64(0), low=1)
    venv = gym.make_vec("biped_envs/AnklePrototype-v0", num_envs=np.int64(2))
    assert venv.num_envs == 2
    venv.close()


def test_load_settings_overrides_at_any_depth():
    """One loader for every settings class: overrides as dotted names or nested mappings, errors naming
    the file, the key and what is allowed."""
    from biped_envs.config import load_settings
    from biped_envs.tasks.teo_squat import TEOSquatSettings

    s = load_settings(TEOSquatSettings, "envs/teo_squat.yaml",
                      {"push.impulse": (1.0, 2.0), "squat": {"hold": 0.5}, "episode_seconds": 6.0})
    assert s.push.impulse == (1.0, 2.0) and s.push.duration == 0.1  # the rest of the section stays
    assert s.squat.hold == 0.5 and s.squat.depth == 0.025 and s.episode_seconds == 6.0
    assert s.reward_weights["com_tracking"] == 2.0
    with pytest.raises(ConfigError, match=r"teo_squat\.yaml:squat: unknown key\(s\) wobble; allowed: .*depth"):
        load_settings(TEOSquatSettings, "envs/teo_squat.yaml", {"squat.wobble": 1})
    with pytest.raises(ConfigError, match=r"teo_squat\.yaml: reward_weights has unknown \['speed'\]"):
        load_settings(TEOSquatSettings, "envs/teo_squat.yaml", {"reward_weights.speed": 1.0})
    with pytest.raises(ConfigError, match=r"teo_squat\.yaml: action_mode='up' is not allowed; choose one of"):
        load_settings(TEOSquatSettings, "envs/teo_squat.yaml", {"action_mode": "up"})
    from agents.experiments.bench import BenchSettings
    with pytest.raises(ConfigError, match=r"default\.yaml: .*steps=0 must be >= 1"):
        load_settings(BenchSettings, "benchmarks/default.yaml", {"steps": 0})
