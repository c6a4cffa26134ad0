"""stable-baselines3 ``VecEnv`` faces of a biped env: the native adapter, DummyVecEnv, SubprocVecEnv.

:class:`NativeVecEnv` adapts :class:`~biped_envs.vector.BipedVectorEnv` (all rows stepped in one
``mujoco.rollout`` batch) to SB3's API, following what SB3's ``DummyVecEnv`` over ``Monitor``-wrapped
single envs returns, so the three choices of :func:`make_vec_env` are interchangeable:

* the vector env runs in Gymnasium's ``SAME_STEP`` autoreset mode: a row that ends is reset in the
  same call, its last observation goes to ``infos[i]["terminal_observation"]`` (from
  ``info["final_obs"]``) and ``dones[i]`` is ``terminated or truncated``;
* ``infos[i]["TimeLimit.truncated"] = truncated and not terminated`` (SB3 bootstraps the value of a
  truncated episode from the terminal observation);
* ``infos[i]["episode"] = {"r", "l", "t"}`` when an episode ends (return rounded to 6 digits,
  length, seconds since construction), as SB3's ``Monitor`` writes it;
* every reward term ``info["reward/<term>"]`` of the task is carried as ``infos[i]["reward/<term>"]``
  so a callback can log the terms one by one;
* rewards are float32 (SB3's buffers), observations keep the observation space's dtype;
* ``seed(s)`` seeds row i with ``s + i`` at the next ``reset()``, as ``DummyVecEnv`` seeds env i,
  and the vector env's row i is bit-identical to the single env seeded with ``s + i``.
"""

from __future__ import annotations

import functools
import time
from typing import Any, Callable, Sequence

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

VEC_ENV_KINDS = ("native", "dummy", "subproc")


class NativeVecEnv(VecEnv):
    """SB3 ``VecEnv`` over a Gymnasium vector env in ``SAME_STEP`` autoreset mode (module docstring)."""

    def __init__(self, venv: gym.vector.VectorEnv):
        mode = venv.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"NativeVecEnv needs a vector env with autoreset_mode=SAME_STEP, got {mode!r}")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._t_start = time.time()
        self._ep_return = np.zeros(self.num_envs)
        self._ep_length = np.zeros(self.num_envs, dtype=np.int64)

    def reset(self) -> np.ndarray:
        if any(s is not None for s in self._seeds):
            base = next(s for s in self._seeds if s is not None)
            seeds = [base + i if s is None else s for i, s in enumerate(self._seeds)]
            obs, info = self.venv.reset(seed=seeds)
        else:
            obs, info = self.venv.reset()
        self.reset_infos = [_row_info(info, i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        self._ep_return[:] = 0.0
        self._ep_length[:] = 0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        rewards = np.asarray(reward, dtype=np.float32)
        dones = np.asarray(terminated | truncated, dtype=bool)
        terms = [k for k in info if k.startswith("reward/")]
        infos: list[dict[str, Any]] = []
        self._ep_return += np.asarray(reward, dtype=np.float64)
        self._ep_length += 1
        for i in range(self.num_envs):
            row: dict[str, Any] = {k: float(info[k][i]) for k in terms}
            row["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if dones[i]:
                row["terminal_observation"] = info["final_obs"][i]
                row["episode"] = {"r": round(float(self._ep_return[i]), 6), "l": int(self._ep_length[i]),
                                  "t": round(time.time() - self._t_start, 6)}
                self._ep_return[i] = 0.0
                self._ep_length[i] = 0
            infos.append(row)
        return obs, rewards, dones, infos

    def close(self) -> None:
        self.venv.close()

    def _indices(self, indices: Any) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The vector env's attribute, once per requested row (the rows share one task)."""
        value = getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """Calls the vector env's method once; its result is repeated per requested row."""
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        return [False for _ in self._indices(indices)]


def _row_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    return {k: v[i] for k, v in info.items() if not k.startswith("_")}


def make_single_env(env_id: str, env_kwargs: dict[str, Any] | None = None) -> gym.Env:
    """One ``Monitor``-wrapped env (importable by SubprocVecEnv's workers)."""
    import biped_envs  # noqa: F401  (registers the ids in a fresh worker process)

    return Monitor(gym.make(env_id, **dict(env_kwargs or {})))


def make_vec_env(env_id: str, num_envs: int, kind: str = "native", env_kwargs: dict[str, Any] | None = None,
                 wrap_native: Callable[[gym.vector.VectorEnv], gym.vector.VectorEnv] | None = None) -> VecEnv:
    """``num_envs`` copies of ``env_id`` as an SB3 VecEnv of ``kind`` (native, dummy or subproc).

    ``wrap_native`` wraps the native vector env before the adapter (e.g. the residual wrapper);
    it is only available with ``kind="native"``.
    """
    import biped_envs  # noqa: F401

    if kind not in VEC_ENV_KINDS:
        raise ValueError(f"vec_env={kind!r} is not known; choose one of {', '.join(VEC_ENV_KINDS)}")
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
    env_kwargs = dict(env_kwargs or {})
    if kind == "native":
        venv = gym.make_vec(env_id, num_envs=num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        if wrap_native is not None:
            venv = wrap_native(venv)
        return NativeVecEnv(venv)
    if wrap_native is not None:
        raise ValueError(f"vec_env={kind!r} cannot carry a residual base controller; use vec_env='native'")
    fns = [functools.partial(make_single_env, env_id, env_kwargs) for _ in range(num_envs)]
    return DummyVecEnv(fns) if kind == "dummy" else SubprocVecEnv(fns)
