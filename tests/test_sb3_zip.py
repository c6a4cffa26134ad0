"""``sb3:PATH`` of a plain stable-baselines3 model zip (a user's own ``model.save``, not a ``biped train`` run): the
algorithm read from the zip, the VecNormalize file beside it or named by ``vecnormalize=FILE``, the spaces checked
against the env, scored by ``evaluate``, ``biped eval`` and ``biped compare``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import A2C, DQN, PPO, SAC, TD3  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize  # noqa: E402

import biped_envs  # noqa: E402, F401  (registers the ids)
from agents.cli import main  # noqa: E402
from agents.evaluate import evaluate  # noqa: E402
from agents.registry import make_policy  # noqa: E402
from agents.rl.artifact import SB3Policy, ZipPolicy, load_normalizer  # noqa: E402

ANKLE = "biped_envs/AnklePrototype-v0"
SHORT = {"episode_seconds": 0.5}


@pytest.fixture(scope="module")
def user_model(tmp_path_factory) -> Path:
    """PPO trained for 256 steps with plain SB3 and a VecNormalize, saved as a user would: model.zip and
    vecnormalize.pkl in one folder (~3 s)."""
    folder = tmp_path_factory.mktemp("user")
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ANKLE, **SHORT)]))
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    model.save(folder / "model.zip")
    venv.save(str(folder / "vecnormalize.pkl"))
    return folder / "model.zip"


def test_plain_ppo_zip_with_its_sibling_normalizer_is_scored(user_model):
    env = gym.make_vec(ANKLE, num_envs=2, **SHORT)
    policy = make_policy(f"sb3:{user_model}", env)
    assert isinstance(policy, ZipPolicy) and policy.algo == "PPO" and policy.num_timesteps == 256
    assert policy.vecnormalize == user_model.with_name("vecnormalize.pkl")
    obs, _ = env.reset(seed=0)
    norm = load_normalizer(policy.vecnormalize)
    expected, _ = PPO.load(user_model, device="cpu").predict(norm.normalize_obs(obs), deterministic=True)
    assert np.array_equal(policy.predict(obs)[0], expected.astype(np.float32))
    result = evaluate(ANKLE, lambda e: make_policy(f"sb3:{user_model}", e), 2, env_kwargs=SHORT,
                      progress=False)["result"]
    assert result["episodes"] == 2 and np.isfinite(result["metrics"]["return_mean"])


def test_the_normalizer_can_be_named_and_the_zip_suffix_left_out(user_model, tmp_path):
    alone = tmp_path / "elsewhere" / "ppo_ankle.zip"
    alone.parent.mkdir()
    shutil.copy(user_model, alone)
    env = gym.make(ANKLE, **SHORT)
    assert make_policy(f"sb3:{alone}", env).vecnormalize is None  # no sibling file: no normalizer
    named = make_policy(f"sb3:{alone.with_suffix('')}", env, vecnormalize=str(user_model.with_name("vecnormalize.pkl")))
    assert named.path == alone and named.vecnormalize == user_model.with_name("vecnormalize.pkl")
    with pytest.raises(ValueError, match="vecnormalize='nope.pkl': no such file"):
        make_policy(f"sb3:{alone}", env, vecnormalize="nope.pkl")
    with pytest.raises(ValueError, match=r"takes only the policy kwarg vecnormalize=FILE; got \['gain'\]"):
        make_policy(f"sb3:{alone}", env, gain=1)


def test_biped_eval_and_compare_score_the_zip(user_model, tmp_path, capsys):
    js = tmp_path / "eval.json"
    assert main(["eval", "--env", ANKLE, "--policy", f"sb3:{user_model}", "--episodes", "1", "--env-kwargs",
                 "episode_seconds=0.5", "--json", str(js), "--quiet"]) == 0
    assert json.loads(js.read_text())["policy"] == f"sb3:{user_model}"
    spec = f"sb3:{user_model}[vecnormalize={user_model.with_name('vecnormalize.pkl')}]"
    cmp = tmp_path / "cmp.json"
    assert main(["compare", "--env", ANKLE, "--policies", f"pid,{spec}", "--episodes", "1", "--env-kwargs",
                 "episode_seconds=0.5", "--json", str(cmp), "--quiet"]) == 0
    assert [r["policy"] for r in json.loads(cmp.read_text())["rows"]] == ["pid", spec]


class _Box3(gym.Env):
    """The ankle's observation box, a 3-D action box."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (10,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(10, np.float32), {}

    def step(self, action):
        return np.zeros(10, np.float32), 0.0, False, False, {}


@pytest.mark.parametrize("algo", [A2C, SAC, TD3], ids=lambda a: a.__name__)
def test_the_algorithm_is_read_from_the_zip(algo, tmp_path):
    path = tmp_path / "m.zip"
    algo("MlpPolicy", gym.make(ANKLE), seed=0, device="cpu").save(path)
    policy = make_policy(f"sb3:{path}", gym.make_vec(ANKLE, num_envs=2))
    assert policy.algo == algo.__name__
    assert policy.predict(np.zeros((2, 10), np.float32))[0].shape == (2, 2)


@pytest.mark.parametrize("make_model, message", ids=["dqn-observation", "ppo-action"], argvalues=[
    (lambda: DQN("MlpPolicy", "CartPole-v1", device="cpu"),
     r"\(DQN\): its observation space is Box\(4,\), env biped_envs/AnklePrototype-v0 has Box\(10,\)$"),
    (lambda: PPO("MlpPolicy", _Box3(), n_steps=64, batch_size=64, device="cpu"),
     r"\(PPO\): its action space is Box\(3,\), env biped_envs/AnklePrototype-v0 has Box\(2,\)$"),
])
def test_other_spaces_are_a_one_line_error_naming_both(make_model, message, tmp_path):
    path = tmp_path / "m.zip"
    make_model().save(path)
    with pytest.raises(ValueError, match=message) as info:
        make_policy(f"sb3:{path}", gym.make(ANKLE))
    assert "\n" not in str(info.value)


def test_a_file_that_is_no_sb3_zip_is_a_clear_error(tmp_path):
    path = tmp_path / "notes.zip"
    path.write_text("not a zip")
    with pytest.raises(ValueError, match="is not a stable-baselines3 model .zip"):
        make_policy(f"sb3:{path}", gym.make(ANKLE))
    with pytest.raises(ValueError, match="neither a run directory nor a model .zip"):
        make_policy(f"sb3:{tmp_path / 'missing'}", gym.make(ANKLE))


def test_a_runs_own_model_zip_is_the_run(tmp_path, user_model):
    """``sb3:RUN_DIR/model.zip`` is the run directory (its residual base, its config), not a plain model."""
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(user_model, run / "model.zip")
    (run / "config.yaml").write_text(f"env: {ANKLE}\nalgo: ppo\nconfig: {{}}\n")
    assert isinstance(make_policy(f"sb3:{run / 'model.zip'}", gym.make(ANKLE)), SB3Policy)
