"""RL infrastructure: the SB3 VecEnv adapter, run directories (save/load, resume, interrupt,
determinism), configuration errors, residual RL and ``biped compare``. Tiny PPO runs only."""

from __future__ import annotations

import csv
import json
import shutil
import warnings
from pathlib import Path

import gymnasium as gym
import yaml
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.vec_env import VecCheckNan  # noqa: E402

from agents.cli import main  # noqa: E402
from agents.registry import make_policy  # noqa: E402
from agents.rl import config as rlconfig  # noqa: E402
from agents.rl.artifact import SB3Policy, latest_checkpoint  # noqa: E402
from agents.rl.residual import ResidualVectorEnv  # noqa: E402
from agents.rl.train import RunError, learn, open_run, prepare  # noqa: E402
from agents.rl.vec_env import NativeVecEnv, make_vec_env  # noqa: E402
from biped_envs.config import ConfigError  # noqa: E402

ANKLE = "biped_envs/AnklePrototype-v0"
SHORT = {"episode_seconds": 0.3}
TINY = ["num_envs=2", "n_steps=64", "batch_size=64", "n_epochs=2", "total_timesteps=256", "eval.freq=128",
        "eval.episodes=2", "checkpoint.freq=128", "env_kwargs.episode_seconds=0.5"]


def tiny_run(path: Path, extra: list[str] = (), **kwargs):
    run = prepare(ANKLE, "ppo", overrides=rlconfig.parse_overrides([*TINY, *extra]), seed=3, run_dir=path,
                  command=["test"], **kwargs)
    return run


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    path = tmp_path_factory.mktemp("rl") / "run"
    run = tiny_run(path)
    model = learn(run, progress=False)
    return run, model


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# --- the VecEnv adapter ---------------------------------------------------------------------------

def test_adapter_matches_dummy_vec_env_bit_for_bit():
    native = make_vec_env(ANKLE, 3, "native", SHORT)
    dummy = make_vec_env(ANKLE, 3, "dummy", SHORT)
    assert native.observation_space == dummy.observation_space and native.action_space == dummy.action_space
    native.seed(5)
    dummy.seed(5)
    assert np.array_equal(native.reset(), dummy.reset())
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(100):   # 30-step episodes: three rounds of resets
        action = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        oa, ra, da, ia = native.step(action)
        ob, rb, db, ib = dummy.step(action)
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb) and np.array_equal(da, db)
        assert ra.dtype == rb.dtype == np.float32
        for x, y in zip(ia, ib):
            assert x["TimeLimit.truncated"] == y["TimeLimit.truncated"]
            assert {k: v for k, v in x.items() if k.startswith("reward/")} == \
                   {k: v for k, v in y.items() if k.startswith("reward/")}
            assert ("terminal_observation" in x) == ("terminal_observation" in y)
            if "terminal_observation" in y:
                ended += 1
                assert np.array_equal(x["terminal_observation"], y["terminal_observation"])
                assert (x["episode"]["r"], x["episode"]["l"]) == (y["episode"]["r"], y["episode"]["l"])
                assert x["TimeLimit.truncated"]   # these episodes end at the time limit
    assert ended == 9
    native.close()
    dummy.close()


def test_sb3_checks():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(gym.make(ANKLE, **SHORT))       # SB3's checker on the single env the adapter batches
    venv = VecCheckNan(make_vec_env(ANKLE, 2, "native", SHORT), raise_exception=True)
    venv.seed(0)
    venv.reset()
    for _ in range(40):
        venv.step(np.ones((2, 2), np.float32))
    assert venv.get_attr("render_mode") == [None, None] and venv.env_is_wrapped(gym.Wrapper) == [False, False]
    with pytest.raises(ValueError, match="SAME_STEP"):
        NativeVecEnv(gym.make_vec(ANKLE, num_envs=2))
    with pytest.raises(ValueError, match="vec_env='bogus'"):
        make_vec_env(ANKLE, 2, "bogus")


# --- run directory ---------------------------------------------------------------------------------

def test_run_directory_contents(trained):
    run, model = trained
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "command.txt", "versions.json", "progress.csv",
                 "eval.csv", "status.json"):
        assert (run.path / name).is_file(), name
    assert list(run.path.glob("events.out.tfevents.*"))
    header = (run.path / "progress.csv").read_text().splitlines()[0].split(",")
    for term in ("tracking", "zmp_margin", "zmp_outside", "control", "alive"):
        assert f"reward_terms/{term}" in header
    assert [int(r["timesteps"]) for r in _rows(run.eval_csv)] == [128, 256]
    assert json.loads((run.path / "status.json").read_text())["status"] == "finished"
    assert model.num_timesteps == 256
    assert latest_checkpoint(run.path).name == "step_0000000256"


def test_save_load_reproduces_actions_with_normalization(trained):
    run, model = trained
    norm = model.get_env()
    env = gym.make_vec(ANKLE, num_envs=4, **SHORT)
    obs, _ = env.reset(seed=11)
    policy = SB3Policy(env, run.path)
    want, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    got, _ = policy.predict(obs)
    assert np.array_equal(got, want.astype(np.float32))
    raw, _ = model.predict(obs, deterministic=True)
    assert not np.array_equal(raw, want)          # the normalization matters, so it was applied
    single, _ = policy.predict(obs[0])   # one observation = a batch of one (batched matmuls may differ in the last bit)
    assert np.array_equal(single, policy.predict(obs[:1])[0][0])
    assert np.array_equal(make_policy(f"sb3:{run.path}", env).predict(obs)[0], got)


def test_resume_continues_step_count_and_schedule(trained, tmp_path):
    run, _ = trained
    path = tmp_path / "resumed"
    shutil.copytree(run.path, path)
    resumed = open_run(path, ANKLE, "ppo", total_timesteps=512, command=["test"])
    model = learn(resumed, resume=True, progress=False)
    assert model.num_timesteps == 512
    assert [int(r["timesteps"]) for r in _rows(path / "eval.csv")] == [128, 256, 384, 512]
    steps = [int(r["time/total_timesteps"]) for r in _rows(path / "progress.csv")]
    assert steps == [128, 256, 384, 512]
    # the linear learning rate continues over the new total T = 512: the update after the rollout
    # ending at t = 384 (logged in the next row) used start * (1 - 384 / 512)
    rates = {int(r["time/total_timesteps"]): r["train/learning_rate"] for r in _rows(path / "progress.csv")}
    start = rlconfig.resolve("ppo", ANKLE)["learning_rate"]["start"]
    assert float(rates[512]) == pytest.approx(start * (1 - 384 / 512), rel=1e-6)
    assert (path / "command.txt").read_text().count("test") == 2


def test_resume_with_overrides_is_a_second_stage(trained, tmp_path):
    """--set / --env-kwargs on --resume change the learning rate and the env from the resumed step on, recorded in
    config.yaml and command.txt (a second training stage without editing the run directory by hand); keys saved
    inside the model (e.g. n_epochs) or shaping the vector env (num_envs) are refused by name."""
    run, _ = trained
    path = tmp_path / "stage2"
    shutil.copytree(run.path, path)
    assert main(["train", "--resume", str(path), "--timesteps", "512", "--quiet", "--set",
                 "learning_rate={schedule: constant, value: 1.0e-5}", "--env-kwargs", "episode_seconds=0.3"]) == 0
    meta = yaml.safe_load((path / "config.yaml").read_text())
    assert meta["config"]["learning_rate"] == {"schedule": "constant", "value": 1.0e-5}
    assert meta["config"]["env_kwargs"]["episode_seconds"] == 0.3 and meta["config"]["total_timesteps"] == 512
    rates = {int(r["time/total_timesteps"]): r["train/learning_rate"] for r in _rows(path / "progress.csv")}
    assert float(rates[512]) == pytest.approx(1.0e-5) and float(rates[256]) != pytest.approx(1.0e-5)
    assert len((path / "command.txt").read_text().splitlines()) == 2   # the first stage's line + the resume's


class _Interrupt(BaseCallback):
    def _on_step(self) -> bool:
        if self.model.num_timesteps >= 200:
            raise KeyboardInterrupt
        return True


def test_interrupted_run_leaves_loadable_checkpoint(tmp_path):
    run = tiny_run(tmp_path / "run")
    with pytest.raises(KeyboardInterrupt):
        learn(run, progress=False, callbacks=[_Interrupt()])
    status = json.loads((run.path / "status.json").read_text())
    assert status == {**status, "status": "interrupted", "num_timesteps": 128}
    env = gym.make_vec(ANKLE, num_envs=2, **SHORT)
    policy = SB3Policy(env, run.path)
    assert policy.num_timesteps == 128
    obs, _ = env.reset(seed=0)
    assert policy.predict(obs)[0].shape == (2, 2)
    model = learn(open_run(run.path, command=["test"]), resume=True, progress=False)
    assert model.num_timesteps == 256


@pytest.mark.parametrize("vec_env", ["native", "dummy"])
def test_same_seed_same_curve(trained, tmp_path, vec_env):
    """A second run (native adapter, or SB3's DummyVecEnv over single envs) learns the same curve."""
    run, _ = trained
    again = tiny_run(tmp_path / "again", [f"vec_env={vec_env}"])
    learn(again, progress=False)
    for name in ("progress.csv", "eval.csv"):
        a, b = _rows(run.path / name), _rows(again.path / name)
        strip = [{k: v for k, v in r.items() if not k.startswith("time/time") and k != "time/fps"} for r in a]
        assert strip == [{k: v for k, v in r.items() if not k.startswith("time/time") and k != "time/fps"}
                         for r in b]
    assert len(_rows(run.path / "progress.csv")) == 2


# --- configuration errors ------------------------------------------------------------------------------

@pytest.mark.parametrize("sets, match", [
    (["bogus=1"], "unknown key 'bogus'; allowed keys: batch_size"),
    (["normalize.bogus=1"], "unknown key 'normalize.bogus'; allowed keys under normalize: clip_obs"),
    (["n_steps=many"], "n_steps='many' has type str; expected int"),
    (["gamma=[1]"], "gamma=\\[1\\] has type list; expected int or float"),
    (["learning_rate={schedule: cosine}"], "learning_rate.schedule='cosine' is not known"),
    (["learning_rate={schedule: linear, start: 1}"], "needs exactly the keys end, schedule, start"),
    (["vec_env=gpu"], "vec_env='gpu' is not known"),
    (["num_envs=0"], "num_envs=0 must be >= 1"),
])
def test_bad_config_values(sets, match):
    with pytest.raises(ConfigError, match=match):
        rlconfig.resolve("ppo", ANKLE, overrides=rlconfig.parse_overrides(sets))


def test_bad_config_files_and_run_dirs(tmp_path, trained):
    with pytest.raises(ConfigError, match="algo='dqn' is not known; choose one of ppo, sac"):
        rlconfig.resolve("dqn", ANKLE)
    bad = tmp_path / "bad.yaml"
    bad.write_text("default: {n_steps: 8}\nbiped_envs/Nope-v0: {}\n")
    with pytest.raises(ConfigError, match="'biped_envs/Nope-v0' is neither 'default' nor a registered env id"):
        rlconfig.resolve("ppo", ANKLE, bad)
    bad.write_text("n_steps: 8\n")
    with pytest.raises(ConfigError, match="needs a 'default' entry"):
        rlconfig.resolve("ppo", ANKLE, bad)
    with pytest.raises(ConfigError, match="--set expects key=value"):
        rlconfig.parse_overrides(["n_steps"])
    with pytest.raises(RunError, match="no such run directory"):
        open_run(tmp_path / "missing")
    run, _ = trained
    with pytest.raises(RunError,
                       match="was made for env 'biped_envs/AnklePrototype-v0', not 'biped_envs/TEOBalance-v0'"):
        open_run(run.path, "biped_envs/TEOBalance-v0")
    with pytest.raises(RunError, match="already holds a run"):
        tiny_run(run.path)
    with pytest.raises(ValueError,
                       match="trained on 'biped_envs/AnklePrototype-v0'; got env 'biped_envs/DoublePendulum-v0'"):
        SB3Policy(gym.make("biped_envs/DoublePendulum-v0"), run.path)
    with pytest.raises(ValueError, match="does not exist"):
        make_policy(f"sb3:{tmp_path / 'nowhere'}", gym.make(ANKLE))


def test_cli_train_errors(tmp_path, capsys):
    with pytest.raises(SystemExit, match="algo='dqn' is not known"):
        main(["train", "--env", ANKLE, "--algo", "dqn", "--run-dir", str(tmp_path / "a")])
    with pytest.raises(SystemExit, match="unknown key 'n_step'"):
        main(["train", "--env", ANKLE, "--algo", "ppo", "--run-dir", str(tmp_path / "b"), "--set", "n_step=64"])
    with pytest.raises(SystemExit, match="no such run directory"):
        main(["train", "--resume", str(tmp_path / "missing")])
    with pytest.raises(SystemExit, match="--env and --algo are required"):
        main(["train", "--algo", "ppo"])
    with pytest.raises(SystemExit, match="residual='nope' is not a registered controller"):
        main(["train", "--env", ANKLE, "--algo", "ppo", "--residual", "nope", "--run-dir", str(tmp_path / "c")])


# --- residual RL ---------------------------------------------------------------------------------------

def _run_zero_residual_against_base(env_id: str, base: str, mode: AutoresetMode, env_kwargs: dict,
                                    base_kwargs: dict | None = None, steps: int = 80,
                                    space: str = "action") -> ResidualVectorEnv:
    """Step ``base`` alone and ``base`` + zero residual side by side on 3 rows (same seeds) through resets;
    assert bit-identical observations, rewards and done flags; return the residual env (its base holds the state)."""
    base_env = gym.make_vec(env_id, num_envs=3, autoreset_mode=mode, **env_kwargs)
    res_env = ResidualVectorEnv(gym.make_vec(env_id, num_envs=3, autoreset_mode=mode, **env_kwargs), base, 0.7,
                                base_kwargs, space)
    policy = make_policy(base, base_env, **(base_kwargs or {}))
    obs_a, _ = base_env.reset(seed=4)
    obs_b, _ = res_env.reset(seed=4)
    state, starts, pending = None, np.ones(3, bool), np.zeros(3, bool)
    zero = np.zeros((3, res_env.single_action_space.shape[0]), np.float32)
    ended = 0
    for _ in range(steps):
        action, state = policy.predict(obs_a, state, starts)
        obs_a, ra, ta, tra, _ = base_env.step(action)
        obs_b, rb, tb, trb, _ = res_env.step(zero)
        assert np.array_equal(obs_a, obs_b) and np.array_equal(ra, rb)
        assert np.array_equal(ta, tb) and np.array_equal(tra, trb)
        done = ta | tra
        ended += int(done.sum())
        if mode == AutoresetMode.SAME_STEP:   # ended rows were reset within this call
            starts = done
        else:                                 # rows that ended last call are reset by this one
            starts, pending = pending, done
    assert ended > 0                          # the comparison went through resets
    return res_env


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_zero_residual_is_the_baseline_bit_for_bit(mode):
    """PID (its integrator is recurrent state) alone vs PID + zero residual, over resets of 3 rows."""
    res_env = _run_zero_residual_against_base(ANKLE, "pid", mode, SHORT)
    assert np.abs(res_env.base.kp).sum() > 0


@pytest.mark.slow
@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_zero_residual_on_zmp_preview_with_its_second_stage_is_the_baseline(mode):
    """zmp-preview with its second stage (a per-row preview controller and ZMP-error FIFO, reset with the row)
    alone vs + zero residual on HOAP3Walk-v0 under pushes, over resets (0.3 s episodes)."""
    kw = {"config": "envs/hoap3_walk_push.yaml", "steps": 1, "push_schedule": [[0.1, 0.8, 0.3]],
          "episode_seconds": 0.3}
    res_env = _run_zero_residual_against_base("biped_envs/HOAP3Walk-v0", "zmp-preview", mode, kw,
                                              {"second_stage": True}, steps=70)
    assert res_env.base._fifo is not None and np.abs(res_env.base._fifo).sum() > 0


WALK_SHORT = {"config": "envs/hoap3_walk_push.yaml", "steps": 1, "push_schedule": [[0.1, 0.8, 0.3]],
              "episode_seconds": 0.3}


def test_zero_task_space_residual_on_zmp_preview_is_the_baseline():
    """residual_space='task': the residual is zmp-preview's ZMP shift (2 numbers, not 28 servo targets);
    a zero one gives zmp-preview's trajectory bit for bit over resets, and a non-zero one moves the ankles."""
    res_env = _run_zero_residual_against_base("biped_envs/HOAP3Walk-v0", "zmp-preview", AutoresetMode.NEXT_STEP,
                                              WALK_SHORT, steps=35, space="task")
    assert res_env.single_action_space.shape == (2,) and res_env.action_space.shape == (3, 2)
    obs, _ = res_env.reset(seed=0)
    base = res_env.base
    zero, _ = base.act_corrected(obs.astype(np.float64), None, np.ones(3, bool), np.zeros((3, 2)))
    shifted, _ = base.act_corrected(obs.astype(np.float64), None, np.ones(3, bool),
                                    np.tile([0.01, 0.0], (3, 1)))
    moved = np.flatnonzero(np.any(shifted != zero, axis=0))
    names = [base.task.model.actuator(int(i)).name for i in moved]
    assert names and all("ankle_pitch" in n for n in names), names   # a forward ZMP shift: the ankle pitches only
    with pytest.raises(ValueError, match="correction has shape"):
        base.act_corrected(obs.astype(np.float64), None, np.ones(3, bool), np.zeros((3, 3)))


def test_task_space_residual_needs_a_base_with_corrections(tmp_path):
    with pytest.raises(ValueError, match="residual_space='task' needs a base controller"):
        tiny_run(tmp_path / "t", ["residual_space=task"], residual="pid")
    with pytest.raises(ValueError, match="residual_space='joint' is not allowed"):
        tiny_run(tmp_path / "u", ["residual_space=joint"], residual="pid")


def test_residual_run_records_its_base(tmp_path):
    run = tiny_run(tmp_path / "res", ["total_timesteps=128", "eval.freq=0", "residual_scale=0.5"], residual="pid")
    learn(run, progress=False)
    assert run.meta["residual"] == {"policy": "pid", "policy_kwargs": {}}
    env = gym.make_vec(ANKLE, num_envs=2, **SHORT)
    policy = SB3Policy(env, run.path)
    assert type(policy.residual.base).__name__ == "PIDPolicy" and policy.residual.scale == 0.5
    obs, _ = env.reset(seed=1)
    action, state = policy.predict(obs, None, np.ones(2, bool))
    base, _ = make_policy("pid", env).predict(obs, None, np.ones(2, bool))
    model_action, _ = policy.model.predict(policy.normalize(obs), deterministic=True)
    assert np.array_equal(action, np.clip(base.astype(np.float64) + 0.5 * model_action, -1, 1).astype(np.float32))
    assert state is not None     # the PID integrator is carried as the policy state


# --- compare -------------------------------------------------------------------------------------------

def test_compare_writes_json_markdown_and_plot(tmp_path, trained, capsys):
    run, _ = trained
    js, md, png = tmp_path / "c.json", tmp_path / "c.md", tmp_path / "c.png"
    assert main(["compare", "--env", ANKLE, "--policies", f"pid,model-matching[variant=thesis],sb3:{run.path}",
                 "--episodes", "2", "--num-envs", "2", "--env-kwargs", "episode_seconds=0.5", "--json", str(js),
                 "--markdown", str(md), "--plot", str(png), "--quiet"]) == 0
    data = json.loads(js.read_text())
    assert set(data) >= {"env", "seed", "episodes", "rows"} and data["episodes"] == 2
    assert [r["policy"] for r in data["rows"]] == ["pid", "model-matching[variant=thesis]", f"sb3:{run.path}"]
    for row in data["rows"]:
        assert {"return_mean", "fall_rate", "fall_rate_ci95", "tracking_rms_deg", "zmp_margin_min_mm",
                "zmp_margin_p5_mm"} <= set(row["metrics"])
    # the same seeds as a single `evaluate` of one policy
    from agents.evaluate import evaluate
    alone = evaluate(ANKLE, lambda env: make_policy("pid", env), 2, env_kwargs={"episode_seconds": 0.5},
                     progress=False)["result"]["metrics"]
    assert data["rows"][0]["metrics"]["return_mean"] == alone["return_mean"]
    text = md.read_text()
    assert "| `pid` |" in text and "tracking RMS (deg)" in text and "fall rate [95 % CI]" in text
    assert png.stat().st_size > 10_000


def test_policy_spec_parsing():
    from agents.experiments.compare import parse_policy_specs
    assert parse_policy_specs("pid,model-matching[variant=thesis,a=0.8],zero") == [
        ("pid", "pid", {}), ("model-matching[variant=thesis,a=0.8]", "model-matching", {"variant": "thesis", "a": 0.8}),
        ("zero", "zero", {})]
    with pytest.raises(ValueError, match="'nope' is not known"):
        parse_policy_specs("pid,nope")
    with pytest.raises(ValueError, match="twice"):
        parse_policy_specs("pid,pid")


@pytest.mark.slow
def test_sac_tiny_run_and_resume(tmp_path):
    sets = ["num_envs=2", "total_timesteps=200", "learning_starts=50", "batch_size=32", "eval.freq=100",
            "eval.episodes=2", "checkpoint.freq=100", "env_kwargs.episode_seconds=0.5", "buffer_size=1000"]
    run = prepare(ANKLE, "sac", overrides=rlconfig.parse_overrides(sets), seed=0, run_dir=tmp_path / "sac",
                  command=["test"])
    assert learn(run, progress=False).num_timesteps == 200
    assert (latest_checkpoint(run.path) / "replay_buffer.pkl").is_file()
    model = learn(open_run(run.path, total_timesteps=300, command=["test"]), resume=True, progress=False)
    assert model.num_timesteps == 300 and model.replay_buffer.size() > 0
    env = gym.make_vec(ANKLE, num_envs=2, **SHORT)
    assert SB3Policy(env, run.path).predict(env.reset(seed=0)[0])[0].shape == (2, 2)


def test_shipped_agent_tracks_better_than_the_pid():
    """ppo-ankle (a PPO residual on the PID) loads by name; on the thesis steps it tracks closer than the PID."""
    from agents.evaluate import evaluate
    from agents.rl.artifact import ZOO, ZOO_DIR, model_files

    path, norm = model_files(ZOO_DIR / ZOO["ppo-ankle"][0])
    assert norm is not None and path.stat().st_size < 2_000_000
    kw = {"episode_seconds": 4.0}
    rms = {name: evaluate(ANKLE, lambda env, name=name: make_policy(name, env), 2, num_envs=2, env_kwargs=kw,
                          progress=False)["result"]["metrics"]["tracking_rms_deg"] for name in ("pid", "ppo-ankle")}
    assert rms["ppo-ankle"] < 0.6 * rms["pid"]


@pytest.mark.slow
def test_compare_push_sweep_and_capture_point_on_teo():
    from agents.experiments.compare import compare, markdown_table, parse_policy_specs
    result, _ = compare("biped_envs/TEOBalance-v0", parse_policy_specs("balance"), 1,
                        env_kwargs={"episode_seconds": 0.5}, push=True, push_kwargs={"trials": 1}, progress=False)
    row = result["rows"][0]
    assert set(row["push_sweep"]) == {"+x", "-x", "+y", "-y"}
    assert all(v["max_recoverable_impulse"] > 0 for v in row["push_sweep"].values())
    assert row["metrics"]["capture_margin_min_mm"] <= row["metrics"]["capture_margin_p5_mm"]
    assert "push +x (N s)" in markdown_table(result) and "CP margin min (mm)" in markdown_table(result)


def test_cli_train_env_kwargs_are_recorded(tmp_path, capsys):
    """``biped train --env-kwargs k=v``: merged over the config's env_kwargs, recorded in config.yaml, and the
    training env is built with them (the free-foot DIP's model has the foot's free joint)."""
    run_dir = tmp_path / "dip"
    argv = ["train", "--env", "biped_envs/DoublePendulum-v0", "--algo", "ppo", "--run-dir", str(run_dir), "--quiet",
            "--set", "num_envs=2", "n_steps=32", "batch_size=32", "n_epochs=1", "total_timesteps=64", "eval.freq=0",
            "checkpoint.freq=64", "env_kwargs.episode_seconds=0.2",
            "--env-kwargs", "task=balance", "base=foot", "config=envs/double_pendulum_foot.yaml"]
    assert main(argv) == 0
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())["config"]["env_kwargs"]
    assert cfg == {"episode_seconds": 0.2, "task": "balance", "base": "foot",
                   "config": "envs/double_pendulum_foot.yaml"}
    env = gym.make_vec("biped_envs/DoublePendulum-v0", num_envs=1, **cfg)
    policy = SB3Policy(env, run_dir)
    obs, _ = env.reset(seed=0)
    assert policy.predict(obs)[0].shape == (1, 2)
    assert env.unwrapped.task.free_foot
    env.close()
    with pytest.raises(SystemExit, match="--resume continues"):
        main(["train", "--resume", str(run_dir), "--num-envs", "4", "--quiet"])
    with pytest.raises(SystemExit, match="--resume cannot change n_epochs, num_envs"):
        main(["train", "--resume", str(run_dir), "--set", "num_envs=4", "n_epochs=3", "--quiet"])


def test_shipped_dip_balance_agent_loads_and_holds_the_clamped_pendulum():
    """ppo-dip-balance (a PPO residual on the ZMP-clipped model matching with a stiff hip, trained on the free foot)
    loads by name; its recorded env kwargs are the free foot's; on the clamped base it keeps the pushed DIP upright."""
    from agents.evaluate import evaluate
    from agents.rl.artifact import ZOO, ZOO_DIR, read_run_config

    assert ZOO["ppo-dip-balance"][1] == "biped_envs/DoublePendulum-v0"
    cfg = read_run_config(ZOO_DIR / ZOO["ppo-dip-balance"][0])
    assert cfg["residual"] == {"policy": "model-matching", "policy_kwargs": {"kp": [25, 400], "kd": [10, 40]}}
    assert cfg["config"]["env_kwargs"] == {"task": "balance", "base": "foot",
                                           "config": "envs/double_pendulum_foot_push_nomargin.yaml"}
    kw = {"task": "balance", "config": "envs/double_pendulum_foot.yaml", "episode_seconds": 4.0}
    m = evaluate("biped_envs/DoublePendulum-v0", lambda env: make_policy("ppo-dip-balance", env), episodes=4, seed=0,
                 num_envs=4, env_kwargs=kw, progress=False)["result"]["metrics"]
    assert m["fall_rate"] == 0.0


def test_dip_stage2_configs_differ_only_where_documented():
    """The stage-2 files of ppo-dip-balance and its ablation: each is its stage-1 file with the pushes weighted
    forward (5-40 N s over -120..120 deg); the agent's turns the ZMP-margin kernel off and keeps the other ZMP terms,
    the ablation's has all four ZMP weights 0 and otherwise the agent's stage-2 rewards."""
    import dataclasses

    from biped_envs.config import load_settings
    from biped_envs.tasks.settings import TaskSettings

    zmp = ("zmp_margin", "zmp_outside", "capture_margin", "zmp_shaping")
    s1, s1_abl, s2, s2_abl = (load_settings(TaskSettings, f"envs/double_pendulum_foot{s}.yaml")
                              for s in ("", "_ablation", "_push_nomargin", "_push_ablation"))
    assert tuple(s2.push.impulse) == (5.0, 40.0) and tuple(s2.push.directions) == (-120.0, 120.0)
    assert s2.reward_weights["zmp_margin"] == 0.0 and all(s2.reward_weights[t] != 0.0 for t in zmp[1:])
    assert all(s2_abl.reward_weights[t] == 0.0 for t in zmp)
    assert dataclasses.replace(s1, push=s2.push, reward_weights=s2.reward_weights) == s2
    assert dataclasses.replace(s1_abl, push=s2.push) == s2_abl
    assert dataclasses.replace(s2, reward_weights=s2_abl.reward_weights) == s2_abl


@pytest.mark.slow
def test_shipped_dip_balance_agent_meets_its_claims():
    """The README's claims for ppo-dip-balance, on the README's seeds (episodes 0..49, push sweep K = 3 from seed 0):
    on the free foot it falls less often than LQR and than the ZMP-clipped model matching; it recovers a larger
    push than both in both directions (+x and -x); on the clamped foot it falls no more than LQR; its minimum ZMP
    margin on the free foot is larger than that of the ablation agent (same training, ZMP-stability reward
    weights 0)."""
    from agents.experiments.compare import compare, parse_policy_specs

    foot = {"task": "balance", "base": "foot", "config": "envs/double_pendulum_foot.yaml"}
    result, _ = compare("biped_envs/DoublePendulum-v0", parse_policy_specs("lqr,model-matching,ppo-dip-balance"), 50,
                        seed=0, num_envs=25, env_kwargs=foot, push=True, push_kwargs={"trials": 3}, progress=False)
    rows = {r["policy"]: r for r in result["rows"]}
    agent = rows["ppo-dip-balance"]
    sweep = {p: {d: r["push_sweep"][d]["max_recoverable_impulse"] for d in ("+x", "-x")} for p, r in rows.items()}
    for base in ("lqr", "model-matching"):
        assert agent["metrics"]["fall_rate"] < rows[base]["metrics"]["fall_rate"]
        for direction in ("+x", "-x"):
            assert sweep["ppo-dip-balance"][direction] > sweep[base][direction]
    result, _ = compare("biped_envs/DoublePendulum-v0", parse_policy_specs("ppo-dip-balance-ablation"), 50, seed=0,
                        num_envs=25, env_kwargs=foot, progress=False)
    ablation = result["rows"][0]["metrics"]
    assert agent["metrics"]["zmp_margin_min_mm"] > ablation["zmp_margin_min_mm"]
    clamped = {"task": "balance", "config": "envs/double_pendulum_foot.yaml"}
    result, _ = compare("biped_envs/DoublePendulum-v0", parse_policy_specs("lqr,ppo-dip-balance"), 50, seed=0,
                        num_envs=25, env_kwargs=clamped, progress=False)
    falls = {r["policy"]: r["metrics"]["fall_rate"] for r in result["rows"]}
    assert falls["ppo-dip-balance"] <= falls["lqr"]


# --- shipped agent ppo-teo-balance ------------------------------------------------------------------
TEO = "biped_envs/TEOBalance-v0"


def test_shipped_teo_balance_agent_is_the_committed_config_and_predicts_deterministically():
    """ppo-teo-balance (a PPO residual on the capture-point ``balance`` controller) loads by name, was trained with
    the committed ``configs/rl/ppo.yaml`` entry (the recorded resolved config equals it, up to the step total the
    run was stopped at) and a recorded seed, is < 2 MB, and acts deterministically: the same observation gives the
    same action, and a batch gives each row's action alone (to float32 rounding: the batched matrix product)."""
    from agents.rl.artifact import ZOO, ZOO_DIR, model_files, read_run_config

    assert ZOO["ppo-teo-balance"][1] == TEO
    run_dir = ZOO_DIR / ZOO["ppo-teo-balance"][0]
    path, norm = model_files(run_dir)
    assert norm is not None and path.stat().st_size < 2_000_000
    run = read_run_config(run_dir)
    assert run["env"] == TEO and run["algo"] == "ppo" and isinstance(run["seed"], int)
    assert run["residual"]["policy"] == "balance"
    committed = rlconfig.resolve("ppo", TEO)
    assert {k: v for k, v in run["config"].items() if k != "total_timesteps"} == \
        {k: v for k, v in committed.items() if k != "total_timesteps"}
    env = gym.make_vec(TEO, num_envs=2, **run["config"]["env_kwargs"])
    obs, _ = env.reset(seed=0)
    policy = make_policy("ppo-teo-balance", env)
    a1, _ = policy.predict(obs)
    a2, _ = make_policy("ppo-teo-balance", env).predict(obs.copy())
    assert a1.shape == (2, env.single_action_space.shape[0]) and np.array_equal(a1, a2)
    np.testing.assert_allclose(policy.predict(obs[1])[0], a1[1], rtol=0, atol=1e-6)
    # the residual is not zero: the agent is not the balance controller itself
    assert not np.array_equal(a1, make_policy("balance", env).predict(obs)[0])
    env.close()


@pytest.mark.slow
def test_shipped_teo_balance_agent_against_the_balance_controller():
    """On the push-sweep protocol (one 0.1 s pelvis push at 1 s, 4 s trials, seeds 0-2), ppo-teo-balance recovers a
    backward (-x) and two sideways (+y, -y) impulses that the capture-point controller does not recover in all three
    trials (above balance's swept maxima 17.8, 44.4 and 43.5 N s by more than the sweep's 0.25 N s tolerance); and
    under 10-30 N s random pushes it falls in fewer of the same 50 seeded episodes."""
    from agents.evaluate import evaluate
    from agents.experiments.push_sweep import run_trials

    impulses = np.repeat(np.array([[-18.5, 0.0], [0.0, 45.0], [0.0, -44.0]]), 3, axis=0)
    seeds = [0, 1, 2] * 3
    venv = gym.make_vec(TEO, num_envs=9, push_schedule=[], episode_seconds=4.0)
    agent = run_trials(venv, make_policy("ppo-teo-balance", venv), impulses, seeds, 1.0).reshape(3, 3)
    base = run_trials(venv, make_policy("balance", venv), impulses, seeds, 1.0).reshape(3, 3)
    venv.close()
    assert agent.all(axis=1).all(), agent
    assert not base.all(axis=1).any(), base
    kw = {"pushes": True, "push_impulse": [10.0, 30.0]}
    rates = {name: evaluate(TEO, lambda env, name=name: make_policy(name, env), episodes=50, seed=0, num_envs=25,
                            env_kwargs=kw, progress=False)["result"]["metrics"]["fall_rate"]
             for name in ("balance", "ppo-teo-balance")}
    assert rates["ppo-teo-balance"] < rates["balance"] < 0.25 + 1e-9, rates
WALK = "biped_envs/HOAP3Walk-v0"
WALK_PUSH = {"config": "envs/hoap3_walk_push.yaml", "pushes": True}


def test_shipped_residual_walker_loads_and_predicts_deterministically():
    """residual-hoap3-walk (a task-space PPO residual on zmp-preview) loads by name, is < 2 MB, records its base (with
    every setting, so new defaults leave it as trained), its residual space and the push benchmark's env kwargs; it
    acts deterministically, and its action is its base's with the ankle targets moved (the ZMP shift) and every other
    servo target unchanged."""
    from agents.rl.artifact import ZOO, ZOO_DIR, model_files, read_run_config

    assert ZOO["residual-hoap3-walk"][1] == WALK
    run_dir = ZOO_DIR / ZOO["residual-hoap3-walk"][0]
    path, norm = model_files(run_dir)
    assert norm is not None and path.stat().st_size < 2_000_000
    run = read_run_config(run_dir)
    assert run["residual"]["policy"] == "zmp-preview" and run["config"]["env_kwargs"] == WALK_PUSH
    assert run["config"]["residual_space"] == "task"
    env = gym.make_vec(WALK, num_envs=2, steps=1, **WALK_PUSH)   # a 1-step plan: same observation layout, cheaper
    obs, _ = env.reset(seed=0)
    agent = make_policy("residual-hoap3-walk", env)
    action = agent.predict(obs)[0]
    base_policy = make_policy("zmp-preview", env, **run["residual"]["policy_kwargs"])   # the base it was trained on
    base = base_policy.predict(obs)[0]
    names = [base_policy.task.model.actuator(i).name for i in range(base.shape[1])]
    env.close()
    assert action.shape == (2, 28) and np.array_equal(action, agent.predict(obs)[0])
    changed = {names[i] for i in np.flatnonzero(np.any(action != base, axis=0))}
    assert changed and all("ankle" in n for n in changed), changed


@pytest.mark.slow
def test_shipped_residual_walker_falls_less_than_zmp_preview_under_pushes():
    """On the push benchmark's first 20 seeds (episode i from reset(seed=1000 + i)), the residual walker falls in fewer
    episodes than its base alone, the walk without push recovery it was trained on (50 episodes: 8 against 28,
    agents/zoo/residual-hoap3-walk/README.md); today's zmp-preview, with push recovery, falls no more than it."""
    from agents.controllers.zmp_preview import without_push_recovery
    from agents.evaluate import evaluate

    specs = {"base": ("zmp-preview", without_push_recovery(WALK)), "residual": ("residual-hoap3-walk", {}),
             "zmp-preview": ("zmp-preview", {})}
    falls = {label: evaluate(WALK, lambda env, n=name, kw=kw: make_policy(n, env, **kw), 20, seed=1000, num_envs=10,
                             env_kwargs=WALK_PUSH, progress=False)["result"]["metrics"]["fall_rate"]
             for label, (name, kw) in specs.items()}
    assert falls["residual"] < falls["base"], falls
    assert falls["zmp-preview"] <= falls["residual"], falls
