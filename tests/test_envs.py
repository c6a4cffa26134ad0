"""Suite-wide environment tests: every id registered in ``biped_envs.ENV_IDS``.

The suite is parametrized over the registry, so a new environment joins it automatically.
Per id: Gymnasium's and stable-baselines3's env checkers, determinism, reward decomposition,
required ``info`` keys, pickling / AsyncVectorEnv, the native vector env and its
bit-identity with single envs across episode ends in both autoreset modes.

Tests that need a pendulum task (balance + pushes, the obs layout ``[q, qd, r, r', r'']``) skip
other task families.
"""

from __future__ import annotations

import functools
import math
import pickle
import warnings
from typing import Any

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import biped_envs
from biped_envs.tasks.pendulum import PendulumTask
from biped_envs.vector import BipedVectorEnv

ALL_IDS = list(biped_envs.ENV_IDS)
#: env-kwarg variants that change an env's spaces or dynamics (the walking envs' torso options, the ramped servo
#: targets): (id, kwargs, slow tier); both robots' torso options in the default tier (about 1 s each), the ramped
#: servos in the slow one
_VARIANTS = [
    ("biped_envs/HOAP3Walk-v0", {"torso": "full", "upper_body_motion": "gait"}, False),
    ("biped_envs/HOAP3Walk-v0", {"torso": "rigid"}, False),
    ("biped_envs/HOAP3Walk-v0", {"torso": "emulator"}, False),
    ("biped_envs/HOAP3Walk-v0", {"torso": "emulator", "emulator_control": "policy"}, False),
    ("biped_envs/HOAP3Walk-v0", {"torso": "emulator", "servo_interpolation": "linear"}, True),
    ("biped_envs/TEOWalk-v0", {"torso": "full", "upper_body_motion": "gait"}, False),
    ("biped_envs/TEOWalk-v0", {"torso": "rigid"}, False),
    ("biped_envs/TEOWalk-v0", {"torso": "emulator"}, False),
    ("biped_envs/TEOWalk-v0", {"torso": "emulator", "emulator_control": "policy"}, False),
]
VARIANTS = [pytest.param(e, kw, marks=[pytest.mark.slow] if slow else [],
                         id="-".join([e.split("/")[1], *map(str, kw.values())])) for e, kw, slow in _VARIANTS]
MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP]

#: warnings of the checkers that are expected and harmless: the observation space is an
#: unbounded Box on purpose (angles, velocities and references have no hard bounds).
BENIGN_WARNINGS = (
    "observation space minimum value is -infinity",
    "observation space maximum value is infinity",
)
REQUIRED_INFO = ("zmp", "zmp_valid", "zmp_margin", "physics_error")


# ----------------------------------------------------------------------------- helpers
@functools.lru_cache(maxsize=1)
def render_available() -> bool:
    """Whether an offscreen MuJoCo renderer can be created in this process."""
    try:
        import mujoco
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
        renderer = mujoco.Renderer(model, width=16, height=16)
        renderer.close()
        return True
    except Exception:  # no OpenGL platform here: render checks are skipped, not failed
        return False


def env_dt(env_id: str) -> float:
    env = gym.make(env_id)
    try:
        return env.unwrapped.task.dt
    finally:
        env.close()


def short(env_id: str, steps: int) -> dict[str, Any]:
    """Kwargs for episodes of exactly ``steps`` control steps."""
    return {"episode_seconds": steps * env_dt(env_id)}


def is_pendulum(env_id: str) -> bool:
    env = gym.make(env_id)
    try:
        return isinstance(env.unwrapped.task, PendulumTask)
    finally:
        env.close()


def require_pendulum(env_id: str) -> None:
    if not is_pendulum(env_id):
        pytest.skip(f"{env_id} is not a pendulum task")


def push_config(env_id: str, write) -> str:
    """A config for ``env_id`` (pendulum) with frequent short pushes."""
    env = gym.make(env_id)
    name = env.unwrapped.task.platform.config
    env.close()
    return write(name, {"push": {"interval": [0.05, 0.15], "duration": 0.03}}, filename="pushes.yaml")


def bits(x: Any) -> bytes:
    """Bit pattern of a value as float64 (bools and ints included), with its shape."""
    a = np.asarray(x)
    return repr(a.shape).encode() + a.astype(np.float64).tobytes()


def assert_same(a: Any, b: Any, what: str) -> None:
    assert bits(a) == bits(b), f"{what}: {a!r} != {b!r}"


def assert_info_same(a: dict, b: dict, what: str) -> None:
    assert a.keys() == b.keys(), f"{what}: info keys {sorted(a)} != {sorted(b)}"
    for key in a:
        assert_same(a[key], b[key], f"{what}: info[{key!r}]")


def actions(space: gym.spaces.Box, steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, size=(steps,) + space.shape).astype(np.float32)


def collect_warnings(fn, *args, **kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn(*args, **kwargs)
    return [str(w.message) for w in caught]


def unexpected(messages: list[str]) -> list[str]:
    return [m for m in messages if not any(b in m for b in BENIGN_WARNINGS)]


# ----------------------------------------------------------------------- env checkers
@pytest.mark.parametrize("task", ["track", "balance"])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_env_checker(env_id, task):
    kwargs = {}
    if task == "balance":
        require_pendulum(env_id)
        kwargs = {"task": "balance"}  # pushes on by default
    env = gym.make(env_id, **kwargs)
    messages = collect_warnings(gym_check_env, env.unwrapped, skip_render_check=not render_available())
    assert not unexpected(messages), unexpected(messages)
    env.close()


@pytest.mark.parametrize("task", ["track", "balance"])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_sb3_env_checker(env_id, task):
    kwargs = {}
    if task == "balance":
        require_pendulum(env_id)
        kwargs = {"task": "balance"}
    env = gym.make(env_id, **kwargs)
    messages = collect_warnings(sb3_check_env, env, warn=True)
    assert not unexpected(messages), unexpected(messages)
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_render_rgb_array(env_id):
    if not render_available():
        pytest.skip("no OpenGL platform for offscreen rendering")
    env = gym.make(env_id, render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 0  # not a blank image
    env.close()


# ------------------------------------------------------------------- rollout contents
def rollout(env: gym.Env, steps: int, seed: int) -> list[tuple]:
    """Random rollout with resets after episode ends; records (kind, obs, reward, term, trunc, info)."""
    acts = actions(env.action_space, steps, seed + 1000)
    obs, info = env.reset(seed=seed)
    out = [("reset", obs, 0.0, False, False, info)]
    for a in acts:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append(("step", obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            out.append(("reset", obs, 0.0, False, False, info))
    return out


@pytest.mark.parametrize("task", ["track", "balance"])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_rollout_info_reward_and_observations(env_id, task):
    kwargs = {}
    if task == "balance":
        require_pendulum(env_id)
        kwargs = {"task": "balance"}
    env = gym.make(env_id, **kwargs)
    steps = int(round(1.2 / env.unwrapped.task.dt))  # long enough for the references to move
    records = rollout(env, steps, seed=3)
    reward_keys = None
    for kind, obs, reward, _terminated, _truncated, info in records:
        assert obs.shape == env.observation_space.shape and obs.dtype == env.observation_space.dtype
        assert np.isfinite(obs).all(), obs
        assert env.observation_space.contains(obs)
        for key in REQUIRED_INFO:
            assert key in info, f"{kind} info lacks {key!r}: {sorted(info)}"
        zmp = np.asarray(info["zmp"])
        assert zmp.shape == (2,) and np.isfinite(zmp).all()
        assert isinstance(info["zmp_valid"], (bool, np.bool_))
        assert isinstance(info["physics_error"], (bool, np.bool_)) and not info["physics_error"]
        assert np.isfinite(info["zmp_margin"]) and np.ndim(info["zmp_margin"]) == 0
        if kind == "reset":
            continue
        assert isinstance(reward, float) and math.isfinite(reward)
        keys = [k for k in info if k.startswith("reward/")]
        assert keys, f"no reward/<term> in info: {sorted(info)}"
        reward_keys = reward_keys or keys
        assert keys == reward_keys, "the reward terms changed between steps"
        total = sum(info[k] for k in keys)
        assert total == reward, (reward, {k: info[k] for k in keys})  # same summation order: exact
        for k in keys:
            assert np.ndim(info[k]) == 0 and math.isfinite(info[k])
    # no constant observation component, except the (zero) reference block of balance tasks
    obs = np.array([r[1] for r in records])
    constant = np.flatnonzero(np.ptp(obs, axis=0) == 0.0)
    if task == "balance":
        layout = env.unwrapped.obs_layout
        ref_cols = np.r_[layout["r"], layout["rd"], layout["rdd"]]
        assert set(constant) <= set(ref_cols), f"constant components {constant}"
        np.testing.assert_array_equal(obs[:, ref_cols], 0.0)
        assert len(records) > steps + 1, "random torques never ended a balance episode"
    else:
        # a one-hot support phase (walking tasks' obs_layout["phase"]) holds still through the initial stance
        layout = getattr(env.unwrapped.task, "obs_layout", {})
        categorical = set(range(obs.shape[1])[layout["phase"]]) if "phase" in layout else set()
        constant = np.array(sorted(set(constant) - categorical), dtype=int)
        assert constant.size == 0, f"observation components {constant} never change"
    env.close()


# --------------------------------------------------------------------------- determinism
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_determinism_same_seed_same_actions(env_id, pendulum_config):
    kwargs = short(env_id, 30)
    variants = [kwargs]
    if is_pendulum(env_id):
        variants.append(dict(kwargs, task="balance", config=push_config(env_id, pendulum_config)))
    for kw in variants:
        env_a, env_b = gym.make(env_id, **kw), gym.make(env_id, **kw)
        acts = actions(env_a.action_space, 200, seed=11)
        # interleaved: no hidden state shared between instances (cached models, buffers)
        oa, ia = env_a.reset(seed=5)
        ob, ib = env_b.reset(seed=5)
        assert_same(oa, ob, "reset obs")
        assert_info_same(ia, ib, "reset")
        ends = 0
        for t, a in enumerate(acts):
            ra = env_a.step(a)
            rb = env_b.step(a.copy())
            for name, x, y in zip(("obs", "reward", "terminated", "truncated"), ra[:4], rb[:4]):
                assert_same(x, y, f"{kw} step {t} {name}")
            assert_info_same(ra[4], rb[4], f"{kw} step {t}")
            if ra[2] or ra[3]:
                ends += 1
                oa, ia = env_a.reset()
                ob, ib = env_b.reset()
                assert_same(oa, ob, f"step {t} reset obs")
                assert_info_same(ia, ib, f"step {t} reset")
        assert ends >= 2, "the rollout should cross episode ends"
        # re-seeding reproduces the first episode from a fresh instance
        env_c = gym.make(env_id, **kw)
        assert_same(env_a.reset(seed=5)[0], env_c.reset(seed=5)[0], "re-seeded reset")
        assert_same(env_a.step(acts[0])[0], env_c.step(acts[0])[0], "re-seeded first step")
        for e in (env_a, env_b, env_c):
            e.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_different_seeds_differ(env_id):
    env = gym.make(env_id)
    o1, _ = env.reset(seed=1)
    o2, _ = env.reset(seed=2)
    assert not np.array_equal(o1, o2), "the reset distribution ignores the seed"
    env.close()


# -------------------------------------------------------------------- pickling / async
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_obs_layout_names_the_whole_observation(env_id):
    """obs_layout: ordered, contiguous, disjoint blocks covering the observation; the same on both faces."""
    env = gym.make(env_id)
    layout = env.unwrapped.obs_layout
    stops = [0] + [sl.stop for sl in layout.values()]
    assert [sl.start for sl in layout.values()] == stops[:-1]
    assert stops[-1] == env.observation_space.shape[0]
    assert all(sl.stop > sl.start for sl in layout.values())
    venv = gym.make_vec(env_id, num_envs=2)
    assert venv.unwrapped.obs_layout == layout
    obs, _ = env.reset(seed=3)
    nj = env.unwrapped.task.njoints
    assert layout["q"] == slice(0, nj) and layout["qd"] == slice(nj, 2 * nj)
    task = env.unwrapped.task
    joints = getattr(task, "joints", task.spec.joints)  # the observed joints (a walking task: the legs)
    assert len(joints) == nj
    joint_pos = [task.model.sensor(f"{j}_pos").adr[0] for j in joints]
    np.testing.assert_array_equal(obs[layout["q"]], env.unwrapped.core.sim.sensordata[0, joint_pos])
    venv.close()
    env.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_env_creators_pickle(env_id):
    kw = short(env_id, 10)
    reference = gym.make(env_id, **kw)
    o_ref, _ = reference.reset(seed=4)
    a = actions(reference.action_space, 1, 0)[0]
    s_ref = reference.step(a)[0]
    spec = pickle.loads(pickle.dumps(gym.spec(env_id)))
    creators = [
        pickle.loads(pickle.dumps(functools.partial(gym.make, env_id, **kw))),
        pickle.loads(cloudpickle.dumps(lambda: gym.make(env_id, **kw))),
        functools.partial(spec.make, **kw),
    ]
    for make in creators:
        env = make()
        o, _ = env.reset(seed=4)
        assert_same(o, o_ref, "reset of an unpickled creator")
        assert_same(env.step(a)[0], s_ref, "step of an unpickled creator")
        env.close()
    reference.close()


# spawn: a fresh interpreter per worker
@pytest.mark.parametrize("context", ["fork", pytest.param("spawn", marks=pytest.mark.slow)])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_async_vector_env_matches_native(env_id, context):
    kw = short(env_id, 8)
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="async",
                        vector_kwargs={"context": context}, **kw)
    native = gym.make_vec(env_id, num_envs=2, **kw)
    try:
        assert isinstance(venv, gym.vector.AsyncVectorEnv)
        oa, _ = venv.reset(seed=7)
        on, _ = native.reset(seed=7)
        assert_same(oa, on, "reset obs")
        for t, a in enumerate(actions(native.action_space, 20, 1)):  # crosses two episode ends
            ra, rn = venv.step(a), native.step(a)
            for name, x, y in zip(("obs", "reward", "terminated", "truncated"), ra[:4], rn[:4]):
                assert_same(x, y, f"step {t} {name}")
    finally:
        venv.close()
        native.close()


# -------------------------------------------------------------------- native vector env
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_make_vec_returns_native_vector_env(env_id):
    single = gym.make(env_id)
    venv = gym.make_vec(env_id, num_envs=4)
    assert isinstance(venv, BipedVectorEnv)
    assert venv.num_envs == 4
    assert venv.single_observation_space == single.observation_space
    assert venv.single_action_space == single.action_space
    assert venv.observation_space.shape == (4,) + single.observation_space.shape
    assert venv.action_space.shape == (4,) + single.action_space.shape
    obs, info = venv.reset(seed=0)
    assert obs.shape == venv.observation_space.shape
    for key in REQUIRED_INFO:
        assert key in info
    obs, reward, terminated, truncated, info = venv.step(venv.action_space.sample())
    assert obs.shape == venv.observation_space.shape and reward.shape == (4,)
    assert terminated.dtype == bool and truncated.dtype == bool
    assert np.isfinite(obs).all()
    for key in REQUIRED_INFO:
        assert len(info[key]) == 4
    assert np.asarray(info["zmp"]).shape == (4, 2)
    venv.close()
    single.close()


def variant_kwargs(env_id: str, variant: str, write) -> tuple[dict[str, Any], int]:
    """(env kwargs, rollout steps) of a single-vs-vector scenario."""
    if variant == "track":
        return short(env_id, 20), 70
    require_pendulum(env_id)
    if variant == "balance_push":  # falls (and pushes) end the rows' episodes at different times
        dt = env_dt(env_id)
        seconds = max(0.4, 60 * dt)
        steps = int(round(2.5 * seconds / dt))
        return dict(task="balance", episode_seconds=seconds, config=push_config(env_id, write)), steps
    if variant == "free_foot":
        env = gym.make(env_id)
        params = env.unwrapped.task.params
        env.close()
        if not hasattr(params, "base"):
            pytest.skip(f"{env_id} has no free-foot base")
        # random references start at random tilts: the foot tips at different times per row
        return dict(short(env_id, 25), base="foot", reference="random"), 80
    raise AssertionError(variant)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("variant", ["track", "balance_push", "free_foot"])
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_vector_equals_single_envs(env_id, variant, mode, pendulum_config):
    """Row i of a vector env reset with seed s is the single env reset with seed s + i,
    bit for bit, across episode ends, with the documented autoreset semantics."""
    n, seed = 3, 21
    kw, steps = variant_kwargs(env_id, variant, pendulum_config)
    venv = gym.make_vec(env_id, num_envs=n, autoreset_mode=mode, **kw)
    envs = [gym.make(env_id, **kw) for _ in range(n)]
    acts = actions(venv.action_space, steps, seed=2)
    vobs, _ = venv.reset(seed=seed)
    for i, env in enumerate(envs):
        assert_same(vobs[i], env.reset(seed=seed + i)[0], f"row {i} reset obs")
    pending = np.zeros(n, dtype=bool)
    end_steps: list[list[int]] = [[] for _ in range(n)]
    pushed = False
    for t, a in enumerate(acts):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        pushed |= bool(np.any(venv.core.sim.xfrc != 0.0))
        for i, env in enumerate(envs):
            where = f"t={t} row {i}"
            if pending[i]:  # NEXT_STEP: this call only resets the row
                obs, _ = env.reset()
                assert_same(vobs[i], obs, f"{where} reset obs")
                assert vrew[i] == 0.0 and not vterm[i] and not vtrunc[i], where
                for key in vinfo:
                    if key.startswith("reward/"):
                        assert vinfo[key][i] == 0.0, f"{where} {key}"
                pending[i] = False
                continue
            obs, reward, terminated, truncated, info = env.step(a[i])
            assert_same(vrew[i], reward, f"{where} reward")
            assert bool(vterm[i]) == terminated and bool(vtrunc[i]) == truncated, where
            done = terminated or truncated
            if not (done and mode == AutoresetMode.SAME_STEP):  # then: final_info, below
                for key, value in info.items():
                    assert_same(vinfo[key][i], value, f"{where} info[{key!r}]")
            if done:
                end_steps[i].append(t)
            if mode == AutoresetMode.NEXT_STEP:
                assert_same(vobs[i], obs, f"{where} obs")
                pending[i] = done
                assert "final_obs" not in vinfo
            elif done:
                assert vinfo["_final_obs"][i] and vinfo["_final_info"][i], where
                assert_same(vinfo["final_obs"][i], obs, f"{where} final_obs")
                final = vinfo["final_info"]
                for key, value in info.items():
                    assert final[f"_{key}"][i], f"{where} final_info mask {key!r}"
                    assert_same(final[key][i], value, f"{where} final_info[{key!r}]")
                reset_obs, _ = env.reset()
                assert_same(vobs[i], reset_obs, f"{where} obs after same-step reset")
            else:
                assert_same(vobs[i], obs, f"{where} obs")
                if "_final_obs" in vinfo:
                    assert not vinfo["_final_obs"][i], where
    ends = [len(e) for e in end_steps]
    assert min(ends) >= 2, f"every row should end at least twice, got {ends}"
    if variant != "track":  # rows must desynchronize for the test to mean something
        assert len({tuple(e) for e in end_steps}) > 1, end_steps
    if variant == "balance_push":
        assert pushed, "no push was applied"
    venv.close()
    for env in envs:
        env.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_vector_matches_sync_vector_env_trajectory(env_id, mode):
    """Obs / rewards / flags / final_obs as Gymnasium's SyncVectorEnv over the same envs."""
    kw = short(env_id, 15)
    native = gym.make_vec(env_id, num_envs=2, autoreset_mode=mode, **kw)
    sync = gym.make_vec(env_id, num_envs=2, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **kw)
    assert_same(native.reset(seed=9)[0], sync.reset(seed=9)[0], "reset obs")
    for t, a in enumerate(actions(native.action_space, 40, 3)):
        rn, rs = native.step(a), sync.step(a)
        for name, x, y in zip(("obs", "reward", "terminated", "truncated"), rn[:4], rs[:4]):
            assert_same(x, y, f"t={t} {name}")
        if "_final_obs" in rs[4]:
            np.testing.assert_array_equal(rn[4]["_final_obs"], rs[4]["_final_obs"])
            for i in np.flatnonzero(rs[4]["_final_obs"]):
                assert_same(rn[4]["final_obs"][i], rs[4]["final_obs"][i], f"t={t} final_obs[{i}]")
    native.close()
    sync.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_vector_reset_rows_report_reset_info(env_id, mode):
    """vector.py promises SyncVectorEnv semantics. There, a row that is reset by an autoreset
    reports the *reset* info (NEXT_STEP: on the reset call; SAME_STEP: at top level, the
    step's info going to final_info) -- so no stale zmp and no stale physics_error."""
    kw = short(env_id, 15)
    native = gym.make_vec(env_id, num_envs=2, autoreset_mode=mode, **kw)
    sync = gym.make_vec(env_id, num_envs=2, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **kw)
    native.reset(seed=9)
    sync.reset(seed=9)
    checked = 0
    previous_done = np.zeros(2, dtype=bool)
    for t, a in enumerate(actions(native.action_space, 40, 3)):
        (_, _, _, _, ni), (_, _, term, trunc, si) = native.step(a), sync.step(a)
        if mode == AutoresetMode.NEXT_STEP:
            reset_rows = np.flatnonzero(previous_done)
            previous_done = term | trunc
        else:
            reset_rows = np.flatnonzero(term | trunc)
        for i in reset_rows:
            for key in REQUIRED_INFO:
                assert_same(ni[key][i], si[key][i], f"t={t} row {i} info[{key!r}] on the reset")
            checked += 1
    assert checked >= 2
    native.close()
    sync.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_vector_returned_data_not_reused(env_id):
    """What a vector step returns must not change when the env steps again (users keep
    infos in buffers); Gymnasium's checker tests this for the single env's observation only."""
    venv = gym.make_vec(env_id, num_envs=2)
    venv.reset(seed=0)
    acts = actions(venv.action_space, 2, 5)
    first = venv.step(acts[0])
    saved = [np.array(x, copy=True) for x in first[:4]]
    saved_info = {k: np.array(v, copy=True) for k, v in first[4].items() if isinstance(v, np.ndarray)}
    venv.step(acts[1])
    for name, x, y in zip(("obs", "reward", "terminated", "truncated"), first[:4], saved):
        assert_same(x, y, f"returned {name} was overwritten by the next step")
    changed = [k for k, v in saved_info.items() if bits(first[4][k]) != bits(v)]
    assert not changed, f"info arrays overwritten by the next step (aliasing internal buffers): {changed}"
    venv.close()


# ------------------------------------------------------------------- balance + pushes
@pytest.mark.parametrize("env_id", ALL_IDS)
def test_balance_with_pushes(env_id, pendulum_config):
    require_pendulum(env_id)
    cfg = push_config(env_id, pendulum_config)
    kw = dict(task="balance", config=cfg)
    env = gym.make(env_id, **kw)
    task = env.unwrapped.task
    assert task.pushes_enabled and gym.make(env_id, task="balance").unwrapped.task.pushes_enabled
    p = task.settings.push
    obs, info = env.reset(seed=0)
    layout = task.obs_layout
    absolute = obs[layout["q"]] @ task.platform.to_absolute.T
    assert np.all(np.abs(absolute) <= math.radians(task.settings.balance_tilt_deg) + 1e-12)
    np.testing.assert_array_equal(obs[np.r_[layout["r"], layout["rd"], layout["rdd"]]], 0.0)
    forces = []
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(int(round(0.6 / task.dt))):
        obs, reward, terminated, truncated, info = env.step(zero)
        forces.append(env.unwrapped.core.sim.xfrc[0, task.push_body].copy())
        if terminated or truncated:
            break
    forces = np.array(forces)
    active = np.linalg.norm(forces, axis=1) > 0
    assert active.any(), "no push within 0.6 s although the interval is 0.05-0.15 s"
    np.testing.assert_array_equal(forces[:, 2:], 0.0)  # horizontal force, no torque
    mag = np.linalg.norm(forces[active], axis=1)
    if task.platform.sagittal:  # the sagittal DIP keeps the push's x component only
        np.testing.assert_array_equal(forces[:, 1], 0.0)
        assert np.all(mag <= p.impulse[1] / p.duration + 1e-9)
    else:
        assert np.all(mag >= p.impulse[0] / p.duration - 1e-9) and np.all(mag <= p.impulse[1] / p.duration + 1e-9)
    # the pushes are what makes the trajectory differ from the unpushed one
    quiet = gym.make(env_id, pushes=False, **kw)
    o1, _ = env.reset(seed=1)
    o2, _ = quiet.reset(seed=1)
    assert_same(o1, o2, "reset with and without pushes")
    differ = False
    for _ in range(int(round(0.4 / task.dt))):
        s1, s2 = env.step(zero), quiet.step(zero)
        differ |= not np.array_equal(s1[0], s2[0])
        if s1[2] or s1[3] or s2[2] or s2[3]:
            break
    assert differ
    env.close()
    quiet.close()


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_trajectories_do_not_depend_on_thread_count(env_id):
    """BatchSim picks its worker threads from a timing estimate; that choice must never change results."""
    kw = short(env_id, 40)
    runs = []
    for threads in (0, 2):
        venv = gym.make_vec(env_id, num_envs=4, num_threads=threads, **kw)
        obs, _ = venv.reset(seed=3)
        out = [obs]
        for a in actions(venv.action_space, 40, 7):
            o, r, te, tr, _ = venv.step(a)
            out += [o, r, te, tr]
        venv.close()
        runs.append(out)
    for x, y in zip(*runs):
        assert_same(x, y, "thread count changed the trajectory")


@pytest.mark.parametrize("env_id, kwargs", VARIANTS)
def test_variant_vector_equals_single_envs(env_id, kwargs):
    """The torso options keep row i of a vector env (seed s) bit-identical to the single env seeded s + i."""
    n, seed, steps = 2, 7, 12
    venv = gym.make_vec(env_id, num_envs=n, **kwargs)
    envs = [gym.make(env_id, **kwargs) for _ in range(n)]
    vobs, _ = venv.reset(seed=seed)
    for i, env in enumerate(envs):
        assert_same(vobs[i], env.reset(seed=seed + i)[0], f"row {i} reset obs")
    for t, a in enumerate(actions(venv.action_space, steps, seed=3)):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        for i, env in enumerate(envs):
            obs, reward, terminated, truncated, info = env.step(a[i])
            assert_same(vobs[i], obs, f"t={t} row {i} obs")
            assert_same(vrew[i], reward, f"t={t} row {i} reward")
            for key, value in info.items():
                assert_same(vinfo[key][i], value, f"t={t} row {i} info[{key!r}]")
    venv.close()
    for env in envs:
        env.close()
