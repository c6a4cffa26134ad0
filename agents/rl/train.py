"""One training run (stable-baselines3 PPO or SAC) and its run directory, the artifact.

Run directory::

    config.yaml        env, algo, seed, residual base (if any), the resolved configuration
    command.txt        the command line that made (or resumed) the run
    versions.json      Python and package versions
    model.zip          the latest model (published from the latest checkpoint / the final save)
    vecnormalize.pkl   its VecNormalize statistics
    progress.csv       SB3's logger (+ TensorBoard events when tensorboard is importable),
                       with the mean of every reward term ``reward_terms/<term>`` per log interval
    eval.csv           deterministic evaluation on fixed seeds every ``eval.freq`` steps
    checkpoints/step_N model.zip + vecnormalize.pkl + checkpoint.json (step count), written into a
                       temporary directory and renamed, so a kill leaves the last one complete
    status.json        running / finished / interrupted, with the step count

Determinism: the same seed and number of envs on CPU give the same learning curve; torch uses
``torch_threads`` threads (1 by default) and ``torch.use_deterministic_algorithms``.
Backends: ``local`` (default) steps the envs in this process (``vec_env`` native / dummy / subproc);
``ray`` (:mod:`agents.rl.ray_backend`) splits the ``num_envs`` rows over ``ray_workers`` Ray actors, each a
native vector env, feeding the same learner. The backend is a run-time choice, not part of the
configuration: rows are seeded alike, so both give the same curve, and a run may resume on either.
Resuming continues the step count (``reset_num_timesteps=False``); since SB3's schedules are
functions of ``1 - t / T`` with T the configured total, they continue too.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from biped_envs.config import ConfigError

from ..controllers.registry import CONTROLLERS, controller_class, controller_names, resolved_kwargs
from ..evaluate import evaluate
from ..provenance import versions
from . import config as rlconfig
from .artifact import ModelPolicy, algo_class, build_base, latest_checkpoint, read_run_config
from .residual import check_scale, check_space
from .run_env import make_run_env

EVAL_FIELDS = ("timesteps", "return_mean", "return_std", "episode_length_mean", "fall_rate",
               "tracking_rms_deg", "zmp_margin_min_mm")


class RunError(ValueError):
    """A run directory is missing, belongs to another env / algo, or cannot be resumed."""


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _copy_atomic(src: Path, dst: Path) -> None:
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


class RewardTermsCallback(BaseCallback):
    """Logs the mean of each ``reward/<term>`` info over the steps of a log interval."""

    def _on_step(self) -> bool:
        infos = self.locals.get("infos") or []
        if infos:
            for key in infos[0]:
                if key.startswith("reward/"):
                    self.logger.record_mean("reward_terms/" + key[len("reward/"):],
                                            float(np.mean([info[key] for info in infos])))
        return True


class ProgressCallback(BaseCallback):
    """A tqdm bar over the run's total steps (starting at the resumed step count)."""

    def __init__(self, total: int, disable: bool = False):
        super().__init__()
        self.total = total
        self.disable = disable
        self.bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, initial=self.model.num_timesteps, unit="step", desc="train",
                        disable=self.disable, file=sys.stderr, dynamic_ncols=True)

    def _on_step(self) -> bool:
        self.bar.update(self.model.num_timesteps - self.bar.n)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class Run:
    """A run directory: its files, checkpoints and evaluation (see the module docstring)."""

    def __init__(self, path: Path, meta: dict[str, Any]):
        self.path = Path(path)
        self.meta = meta
        self.cfg = meta["config"]

    @property
    def eval_csv(self) -> Path:
        return self.path / "eval.csv"

    def write_status(self, status: str, num_timesteps: int) -> None:
        _write_atomic(self.path / "status.json", json.dumps({"status": status, "num_timesteps": int(num_timesteps),
                                                             "time": time.strftime("%Y-%m-%dT%H:%M:%S%z")}))

    def checkpoint(self, model: Any, venv: VecEnv) -> Path:
        """Save model + normalization + step count to checkpoints/step_N atomically; publish; prune."""
        folder = self.path / "checkpoints"
        folder.mkdir(exist_ok=True)
        step = int(model.num_timesteps)
        final = folder / f"step_{step:010d}"
        if (final / "checkpoint.json").is_file():
            return final
        tmp = folder / f".tmp_step_{step:010d}"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        model.save(str(tmp / "model.zip"))
        if isinstance(venv, VecNormalize):
            venv.save(str(tmp / "vecnormalize.pkl"))
        if getattr(model, "replay_buffer", None) is not None:
            model.save_replay_buffer(str(tmp / "replay_buffer.pkl"))
        (tmp / "checkpoint.json").write_text(json.dumps({"num_timesteps": step}))
        shutil.rmtree(final, ignore_errors=True)
        os.rename(tmp, final)
        self.publish(final)
        keep = int(self.cfg.get("checkpoint", {}).get("keep", 2))
        done = sorted(p for p in folder.glob("step_*") if (p / "checkpoint.json").is_file())
        for old in done[:-keep] if keep > 0 else []:
            shutil.rmtree(old, ignore_errors=True)
        return final

    def publish(self, checkpoint: Path) -> None:
        """Copy a checkpoint's model and statistics to the run directory's top level (atomically each)."""
        for name in ("model.zip", "vecnormalize.pkl"):
            if (checkpoint / name).is_file():
                _copy_atomic(checkpoint / name, self.path / name)


class _PeriodicCallback(BaseCallback):
    """Calls :meth:`fire` every ``freq`` env steps (all rows together; 0 = never), counted from the start
    of training (a resumed run counts from its restored step)."""

    def __init__(self, run: Run, freq: int):
        super().__init__()
        self.run = run
        self.freq = freq
        self.last = 0

    def _on_training_start(self) -> None:
        self.last = self.model.num_timesteps

    def _on_step(self) -> bool:
        if self.freq > 0 and self.model.num_timesteps - self.last >= self.freq:
            self.last = self.model.num_timesteps
            self.fire()
        return True

    def fire(self) -> None:
        raise NotImplementedError


class CheckpointCallback(_PeriodicCallback):
    """Checkpoint every ``freq`` env steps (all rows together)."""

    def fire(self) -> None:
        self.run.checkpoint(self.model, self.training_env)
        self.run.write_status("running", self.model.num_timesteps)


class EvalCallback(_PeriodicCallback):
    """Every ``freq`` steps: :func:`agents.evaluate.evaluate` of the deterministic policy on fixed seeds."""

    def __init__(self, run: Run, freq: int, episodes: int, seed: int):
        super().__init__(run, freq)
        self.episodes = episodes
        self.seed = seed

    def fire(self) -> None:
        self.evaluate()

    def evaluate(self) -> dict[str, Any]:
        import pickle

        env = self.training_env
        normalize = None
        if isinstance(env, VecNormalize) and env.norm_obs:
            frozen = pickle.loads(pickle.dumps(env))   # statistics only (VecNormalize drops its venv)
            frozen.training = False
            normalize = frozen.normalize_obs
        meta = self.run.meta

        def factory(venv: Any) -> ModelPolicy:
            return ModelPolicy(self.model, normalize, build_base(venv, meta.get("residual"), self.run.cfg))

        out = evaluate(meta["env"], factory, self.episodes, seed=self.seed, num_envs=self.episodes,
                       env_kwargs=self.run.cfg.get("env_kwargs", {}), progress=False)
        if out["result"].get("interrupted"):   # evaluate keeps Ctrl-C to itself; training must stop too
            raise KeyboardInterrupt
        metrics = out["result"]["metrics"]
        row = {"timesteps": int(self.model.num_timesteps), **{k: metrics.get(k, "") for k in EVAL_FIELDS[1:]}}
        new = not self.run.eval_csv.exists()
        with open(self.run.eval_csv, "a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
            if new:
                writer.writeheader()
            writer.writerow(row)
        for key, value in row.items():
            if key != "timesteps" and value != "":
                self.logger.record("eval/" + key, value)
        return row


def _logger(run_dir: Path, resume_step: int | None) -> Logger:
    """SB3 logger writing progress.csv (continued on resume, rows past the checkpoint dropped) and TensorBoard."""
    path = run_dir / "progress.csv"
    kept: list[str] = []
    if resume_step is not None and path.is_file():
        lines = path.read_text().splitlines()
        if lines:
            header = lines[0].split(",")
            col = header.index("time/total_timesteps") if "time/total_timesteps" in header else None
            kept = [lines[0]] + [ln for ln in lines[1:]
                                 if col is None or float(ln.split(",")[col] or 0) <= resume_step]
    fmt = CSVOutputFormat(str(path))
    if kept:
        fmt.file.write("\n".join(kept) + "\n")
        fmt.file.flush()
        fmt.keys = kept[0].split(",")
    formats: list[Any] = [fmt]
    try:
        import tensorboard  # noqa: F401
        formats.append(TensorBoardOutputFormat(str(run_dir)))
    except ImportError:
        pass
    return Logger(str(run_dir), formats)


def _trim_eval(run: Run, step: int) -> None:
    if not run.eval_csv.is_file():
        return
    with open(run.eval_csv, newline="") as f:
        rows = [r for r in csv.DictReader(f) if int(r["timesteps"]) <= step]
    with open(run.eval_csv, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
        writer.writeheader()
        writer.writerows(rows)


BACKENDS = ("local", "ray")


def _make_backend_env(meta: dict[str, Any], backend: str, workers: int | None, address: str | None) -> VecEnv:
    """The run's VecEnv on ``backend`` (module docstring)."""
    if backend not in BACKENDS:
        raise ConfigError(f"backend={backend!r} is not allowed; choose one of {', '.join(BACKENDS)}")
    if backend == "local":
        return make_run_env(meta)
    from .ray_backend import RayVecEnv

    cfg = meta["config"]
    if cfg.get("vec_env", "native") != "native":
        raise ConfigError("--backend ray runs native vector envs in its workers; vec_env must be native")
    n = int(cfg["num_envs"])
    return RayVecEnv(meta, n, int(workers) if workers is not None else min(n, os.cpu_count() or 1), address)


def _normalized(venv: VecEnv, cfg: dict[str, Any]) -> VecEnv:
    norm = cfg.get("normalize", {})
    if not (norm.get("obs", False) or norm.get("reward", False)):
        return venv
    return VecNormalize(venv, norm_obs=norm.get("obs", False), norm_reward=norm.get("reward", False),
                        clip_obs=float(norm.get("clip_obs", 10.0)), clip_reward=float(norm.get("clip_reward", 10.0)),
                        gamma=float(norm.get("gamma", cfg.get("gamma", 0.99))))


def default_run_dir(env_id: str, algo: str, seed: int) -> Path:
    return Path("runs") / f"{env_id.split('/')[-1]}-{algo}-seed{seed}"


def _set_threads(cfg: dict[str, Any]) -> None:
    import torch

    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    torch.use_deterministic_algorithms(True)


def prepare(env_id: str, algo: str, config_path: str | None = None, overrides: dict[str, Any] | None = None,
            seed: int = 0, run_dir: str | os.PathLike | None = None, residual: str | None = None,
            residual_kwargs: dict[str, Any] | None = None, command: Sequence[str] | None = None) -> Run:
    """Check everything and create a fresh run directory (no training yet)."""
    import biped_envs

    if env_id not in biped_envs.ENV_IDS:
        raise ConfigError(f"env={env_id!r} is not registered; choose one of {', '.join(biped_envs.ENV_IDS)}")
    cfg = rlconfig.resolve(algo, env_id, config_path, overrides)
    if residual is not None:
        if residual not in CONTROLLERS:
            raise ConfigError(f"residual={residual!r} is not a registered controller; choose one of "
                              f"{', '.join(controller_names(env_id))}")
        if cfg.get("vec_env", "native") != "native":
            raise ConfigError("a residual run needs vec_env=native (the base controller lives in the vector wrapper)")
        check_scale(cfg.get("residual_scale", 1.0))
        try:
            check_space(cfg.get("residual_space", "action"), residual, controller_class(residual))
        except ValueError as err:
            raise ConfigError(str(err)) from None
    path = Path(run_dir) if run_dir is not None else default_run_dir(env_id, algo, seed)
    if (path / "config.yaml").exists():
        raise RunError(f"run directory {str(path)!r} already holds a run; use --resume {path} or another --run-dir")
    meta = {"env": env_id, "algo": algo, "seed": int(seed),
            "residual": {"policy": residual, "policy_kwargs": resolved_kwargs(residual, env_id, residual_kwargs)}
            if residual else None,
            "config": cfg}
    path.mkdir(parents=True, exist_ok=True)
    _write_atomic(path / "config.yaml", yaml.safe_dump(meta, sort_keys=False))
    (path / "versions.json").write_text(json.dumps(versions(), indent=2))
    _append_command(path, command)
    return Run(path, meta)


def _append_command(path: Path, command: Sequence[str] | None) -> None:
    import shlex

    line = shlex.join(list(command) if command is not None else sys.argv)
    with open(path / "command.txt", "a") as f:
        f.write(line + "\n")


#: keys a resumed run may change (the others fix the vector env's shape, the saved model's and normalizer's
#: structure, or are algorithm settings saved inside model.zip; only the schedules are re-applied on load)
RESUMABLE = ("total_timesteps", "env_kwargs", "eval", "checkpoint", "residual_scale", "torch_threads",
             "learning_rate", "clip_range")


def open_run(run_dir: str | os.PathLike, env_id: str | None = None, algo: str | None = None,
             total_timesteps: int | None = None, command: Sequence[str] | None = None,
             overrides: dict[str, Any] | None = None) -> Run:
    """An existing run directory to resume; checks it belongs to ``env_id`` / ``algo`` when given.

    ``overrides`` (``--set`` / ``--env-kwargs`` on ``--resume``) change the recorded configuration from the
    resumed step on, e.g. a second training stage on another env config or learning rate; they are merged into
    ``config.yaml`` (checked like a new run's) and the command line is appended to ``command.txt``, so the run
    directory still records how it was made. Keys outside :data:`RESUMABLE` are refused."""
    path = Path(run_dir)
    if not path.is_dir():
        raise RunError(f"--resume {str(path)!r}: no such run directory")
    try:
        meta = read_run_config(path)
    except ValueError as exc:
        raise RunError(f"--resume: {exc}") from exc
    if env_id is not None and env_id != meta["env"]:
        raise RunError(f"run directory {str(path)!r} was made for env {meta['env']!r}, not {env_id!r}")
    if algo is not None and algo != meta["algo"]:
        raise RunError(f"run directory {str(path)!r} was made for algo {meta['algo']!r}, not {algo!r}")
    if latest_checkpoint(path) is None:
        raise RunError(f"run directory {str(path)!r} holds no complete checkpoint to resume from")
    overrides = dict(overrides or {})
    frozen = sorted(k for k in overrides if k not in RESUMABLE)
    if frozen:
        raise RunError(f"--resume cannot change {', '.join(frozen)}; it may change {', '.join(RESUMABLE)} "
                       f"(start a new run for the others)")
    if total_timesteps is not None:
        overrides["total_timesteps"] = int(total_timesteps)
    if overrides:
        meta["config"] = rlconfig.merge(meta["config"], overrides)
        rlconfig.check(meta["algo"], meta["config"], "--resume overrides")
        _write_atomic(path / "config.yaml", yaml.safe_dump(meta, sort_keys=False))
    _append_command(path, command)
    return Run(path, meta)


def learn(run: Run, resume: bool = False, progress: bool = True, callbacks: Sequence[BaseCallback] = (),
          backend: str = "local", workers: int | None = None, address: str | None = None) -> Any:
    """Train ``run`` to its configured total; returns the model. Ctrl-C keeps the last checkpoint
    (published to the top level, status "interrupted") and re-raises KeyboardInterrupt. ``backend``
    ``"ray"`` steps the envs in ``workers`` Ray actors (default: one per CPU, at most ``num_envs``) on a
    local Ray instance or the cluster at ``address``."""
    meta, cfg = run.meta, run.cfg
    _set_threads(cfg)
    cls = algo_class(meta["algo"])
    venv = _make_backend_env(meta, backend, workers, address)
    resume_step = None
    if resume:
        ckpt = latest_checkpoint(run.path)
        norm_path = ckpt / "vecnormalize.pkl"
        if norm_path.is_file():
            venv = VecNormalize.load(str(norm_path), venv)
            venv.training = True
        kwargs = rlconfig.algo_kwargs(meta["algo"], cfg)
        custom = {k: kwargs[k] for k in ("learning_rate", "clip_range") if k in kwargs}
        if "learning_rate" in custom:
            custom["lr_schedule"] = custom["learning_rate"]
        model = cls.load(str(ckpt / "model.zip"), env=venv, device="cpu", custom_objects=custom)
        model.set_random_seed(meta["seed"] + int(model.num_timesteps))
        buffer = ckpt / "replay_buffer.pkl"
        if buffer.is_file() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(str(buffer))
        resume_step = int(model.num_timesteps)
        _trim_eval(run, resume_step)
    else:
        venv = _normalized(venv, cfg)
        model = cls(cfg.get("policy", "MlpPolicy"), venv, seed=meta["seed"], device="cpu", verbose=0,
                    **rlconfig.algo_kwargs(meta["algo"], cfg))
    model.set_logger(_logger(run.path, resume_step))
    total = int(cfg["total_timesteps"])
    remaining = total - int(model.num_timesteps)
    ev = cfg.get("eval", {})
    ck = cfg.get("checkpoint", {})
    cbs = [RewardTermsCallback(), ProgressCallback(total, disable=not progress),
           EvalCallback(run, int(ev.get("freq", 0)), int(ev.get("episodes", 4)), int(ev.get("seed", 10000))),
           CheckpointCallback(run, int(ck.get("freq", 0))), *callbacks]
    run.write_status("running", model.num_timesteps)
    try:
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=CallbackList(cbs), reset_num_timesteps=not resume,
                        log_interval=1, progress_bar=False)
    except KeyboardInterrupt:
        last = latest_checkpoint(run.path)
        if last is not None:
            run.publish(last)
        step = json.loads((last / "checkpoint.json").read_text())["num_timesteps"] if last else 0
        run.write_status("interrupted", step)
        model.logger.close()
        venv.close()
        raise
    run.checkpoint(model, model.get_env())
    run.write_status("finished", model.num_timesteps)
    model.logger.close()
    venv.close()
    return model


def train(env_id: str, algo: str, **kwargs: Any) -> Run:
    """:func:`prepare` a run directory and :func:`learn` it (keywords of both)."""
    progress = kwargs.pop("progress", True)
    callbacks = kwargs.pop("callbacks", ())
    backend = {k: kwargs.pop(k) for k in ("backend", "workers", "address") if k in kwargs}
    run = prepare(env_id, algo, **kwargs)
    learn(run, progress=progress, callbacks=callbacks, **backend)
    return run


def resume(run_dir: str | os.PathLike, env_id: str | None = None, algo: str | None = None,
           total_timesteps: int | None = None, command: Sequence[str] | None = None,
           progress: bool = True, callbacks: Sequence[BaseCallback] = ()) -> Run:
    """Continue a run from its latest checkpoint to its (or a new) total."""
    run = open_run(run_dir, env_id, algo, total_timesteps, command)
    learn(run, resume=True, progress=progress, callbacks=callbacks)
    return run
