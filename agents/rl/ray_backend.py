"""``biped train --backend ray``: stable-baselines3's learner fed by native vector envs in Ray actors.

Choice (documented in the README): SB3 with Ray-hosted vector envs rather than RLlib. Only the env stepping
moves; the learner, the algorithms' hyperparameters, VecNormalize, the residual wrapper, the callbacks and
the run directory (``model.zip``, ``vecnormalize.pkl``, checkpoints, ``eval.csv``; what ``sb3:RUN_DIR`` and
the zoo load) stay those of ``biped train``. RLlib would bring its own PPO, its own checkpoint format and its
own env runners, i.e. a second training stack to keep in step with the first.

:class:`RayVecEnv` is an SB3 ``VecEnv`` of ``num_envs`` rows split over ``workers`` Ray actors
(:class:`EnvWorker`), each holding a :class:`~agents.rl.vec_env.NativeVecEnv` of its contiguous share of the
rows (``numpy.array_split`` sizes). ``step_async`` sends every actor its slice of the actions,
``step_wait`` gathers and concatenates the results in row order. Row i is seeded ``seed + i`` exactly as in
the local native VecEnv of ``num_envs`` rows, and every row is bit-identical to the single env of its seed,
so a Ray run and a local run with the same seed and total ``num_envs`` follow the same learning curve.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from .run_env import make_run_env


class EnvWorker:
    """A Ray actor body: one native SB3 VecEnv of ``num_envs`` rows built from the run's ``meta``."""

    def __init__(self, meta: dict[str, Any], num_envs: int):
        import os

        os.environ.setdefault("OMP_NUM_THREADS", "1")
        cfg = dict(meta["config"], num_envs=int(num_envs), vec_env="native")
        self.venv = make_run_env(dict(meta, config=cfg))

    def spaces(self) -> tuple[Any, Any]:
        return self.venv.observation_space, self.venv.action_space

    def reset(self, seeds: Sequence[int | None]) -> tuple[np.ndarray, list[dict[str, Any]]]:
        self.venv._seeds = list(seeds)
        obs = self.venv.reset()
        return obs, self.venv.reset_infos

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        self.venv.step_async(actions)
        return self.venv.step_wait()

    def get_attr(self, name: str, indices: Sequence[int]) -> list[Any]:
        return self.venv.get_attr(name, list(indices))

    def set_attr(self, name: str, value: Any, indices: Sequence[int]) -> None:
        self.venv.set_attr(name, value, list(indices))

    def env_method(self, name: str, args: tuple, kwargs: dict[str, Any], indices: Sequence[int]) -> list[Any]:
        return self.venv.env_method(name, *args, indices=list(indices), **kwargs)

    def close(self) -> None:
        self.venv.close()


class RayVecEnv(VecEnv):
    """SB3 ``VecEnv`` over ``workers`` Ray actors, each a native vector env (module docstring).

    ``address``: join that Ray cluster (``auto`` or ``HOST:PORT``); None starts a local instance with one CPU
    per worker (shut down again by :meth:`close`).
    """

    def __init__(self, meta: dict[str, Any], num_envs: int, workers: int, address: str | None = None):
        try:
            import ray
        except ImportError as exc:
            raise RuntimeError("--backend ray needs Ray: pip install -e '.[ray]'") from exc
        if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= num_envs:
            raise ValueError(f"workers={workers!r} must be an int in [1, num_envs={num_envs}]")
        self._ray = ray
        self._started = not ray.is_initialized()
        if self._started:
            if address is None:
                ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=address, log_to_driver=False)
        sizes = [len(part) for part in np.array_split(np.arange(num_envs), workers)]
        self._bounds = np.cumsum([0] + sizes)
        actor = ray.remote(num_cpus=1)(EnvWorker)
        self._workers = [actor.remote(meta, size) for size in sizes]
        obs_space, act_space = ray.get(self._workers[0].spaces.remote())
        super().__init__(num_envs, obs_space, act_space)
        self._pending: list[Any] | None = None

    def _split(self, rows: Sequence[Any]) -> list[Sequence[Any]]:
        return [rows[a:b] for a, b in zip(self._bounds[:-1], self._bounds[1:])]

    def _owners(self, indices: Any) -> list[tuple[int, list[int]]]:
        """(worker, its local row indices) for global row ``indices`` (None: all)."""
        if indices is None:
            rows = list(range(self.num_envs))
        elif isinstance(indices, (int, np.integer)):
            rows = [int(indices)]
        else:
            rows = [int(i) for i in indices]
        owners: dict[int, list[int]] = {}
        for row in rows:
            w = int(np.searchsorted(self._bounds, row, side="right") - 1)
            owners.setdefault(w, []).append(row - int(self._bounds[w]))
        return list(owners.items())

    def reset(self) -> np.ndarray:
        results = self._ray.get([w.reset.remote(list(s)) for w, s in zip(self._workers, self._split(self._seeds))])
        self.reset_infos = [info for _, infos in results for info in infos]
        self._reset_seeds()
        self._reset_options()
        return np.concatenate([obs for obs, _ in results])

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions)
        self._pending = [w.step.remote(a) for w, a in zip(self._workers, self._split(actions))]

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        results = self._ray.get(self._pending)
        self._pending = None
        obs = np.concatenate([r[0] for r in results])
        rewards = np.concatenate([r[1] for r in results])
        dones = np.concatenate([r[2] for r in results])
        infos = [info for r in results for info in r[3]]
        return obs, rewards, dones, infos

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        out: list[Any] = []
        for w, rows in self._owners(indices):
            out += self._ray.get(self._workers[w].get_attr.remote(attr_name, rows))
        return out

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        self._ray.get([self._workers[w].set_attr.remote(attr_name, value, rows) for w, rows in self._owners(indices)])

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        out: list[Any] = []
        for w, rows in self._owners(indices):
            out += self._ray.get(self._workers[w].env_method.remote(method_name, method_args, method_kwargs, rows))
        return out

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * sum(len(rows) for _, rows in self._owners(indices))

    def close(self) -> None:
        ray = self._ray
        try:
            ray.get([w.close.remote() for w in self._workers])
        finally:
            for w in self._workers:
                ray.kill(w)
            self._workers = []
            if self._started:
                ray.shutdown()
