"""``biped train``: train an SB3 agent (PPO / SAC) into a run directory (:mod:`agents.rl.train`); registered on the
``biped`` parser by :func:`add_train_command`, whose help and examples are the user's documentation."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .args import add_command, fail, parse_pairs


def cmd_train(args: argparse.Namespace) -> int:
    from biped_envs.config import ConfigError

    from ..rl import config as rlconfig
    from ..rl.train import RunError, learn, open_run, prepare

    command = ["biped", *sys.argv[1:]] if args.command_line is None else args.command_line
    try:
        if args.resume:
            if args.config or args.residual or args.num_envs or args.vec_env:
                raise RunError("--resume continues the recorded configuration; only --timesteps, --set and "
                               "--env-kwargs may change it")
            overrides = rlconfig.parse_overrides(args.set)
            env_kwargs = parse_pairs(args.env_kwargs, "--env-kwargs")
            if env_kwargs:
                overrides = rlconfig.merge(overrides, {"env_kwargs": env_kwargs})
            run = open_run(args.resume, args.env, args.algo, args.timesteps, command, overrides)
            resume = True
        else:
            if args.env is None or args.algo is None:
                raise RunError("--env and --algo are required (unless --resume DIR)")
            rlconfig.check_algo(args.algo)
            overrides = rlconfig.parse_overrides(args.set)
            env_kwargs = parse_pairs(args.env_kwargs, "--env-kwargs")
            if env_kwargs:  # merged over the config's env_kwargs; recorded in the run's config.yaml
                overrides = rlconfig.merge(overrides, {"env_kwargs": env_kwargs})
            for key, value in (("total_timesteps", args.timesteps), ("num_envs", args.num_envs),
                               ("vec_env", args.vec_env)):
                if value is not None:
                    overrides[key] = value
            run = prepare(args.env, args.algo, args.config, overrides, seed=args.seed, run_dir=args.run_dir,
                          residual=args.residual,
                          residual_kwargs=parse_pairs(args.residual_kwargs, "--residual-kwargs"), command=command)
            resume = False
    except (ConfigError, RunError, ValueError, TypeError) as exc:
        raise fail(exc) from None
    print(f"run directory {run.path}")
    try:
        learn(run, resume=resume, progress=not args.quiet, backend=args.backend, workers=args.workers,
              address=args.address)
    except KeyboardInterrupt:
        print(f"interrupted: the last checkpoint is kept; continue with: biped train --resume {run.path}")
        return 130
    except (ConfigError, RuntimeError, ValueError) as exc:
        raise fail(exc) from None
    print(f"finished: {run.path / 'model.zip'} "
          f"(evaluate with: biped eval --env {run.meta['env']} --policy sb3:{run.path})")
    return 0


def add_train_command(sub: Any) -> None:
    """Add ``train`` to the ``biped`` subparsers ``sub``."""
    p = add_command(sub, "train", "train a stable-baselines3 agent (PPO or SAC) into a run directory", examples=[
        "biped train --env biped_envs/AnklePrototype-v0 --algo ppo --timesteps 600000 --seed 0 "
        "--run-dir runs/ppo-ankle",
        "biped train --resume runs/ppo-ankle",
        "biped train --resume runs/dip --timesteps 1100000 --set \"learning_rate={schedule: constant, value: 2.0e-4}\"",
        "biped train --env biped_envs/DoublePendulum-v0 --algo ppo --env-kwargs task=balance base=foot "
        "--run-dir runs/ppo-dip-balance",
        "biped train --env biped_envs/TEOBalance-v0 --algo ppo --residual balance --set residual_scale=0.2",
        "biped train --env biped_envs/TEOBalance-v0 --algo ppo --num-envs 16 --backend ray --workers 4"],
        details="The run directory (config.yaml, checkpoints/, model.zip, vecnormalize.pkl) is the artifact: "
                "score it with biped eval --policy sb3:RUN_DIR, continue it with --resume RUN_DIR (a later stage "
                "may change --timesteps, --set and --env-kwargs). Hyperparameters come from configs/rl/<algo>.yaml "
                "or --config, overridden by --set.")
    p.add_argument("--env", default=None, help="env id (required unless --resume)")
    p.add_argument("--algo", default=None, help="ppo or sac (required unless --resume)")
    p.add_argument("--config", default=None, help="hyperparameter file (None: configs/rl/<algo>.yaml)")
    p.add_argument("--timesteps", type=int, default=None,
                   help="total env steps, all envs together (None: the config's total_timesteps)")
    p.add_argument("--seed", type=int, default=0, help="seed of the env rows, the policy and SB3")
    p.add_argument("--num-envs", type=int, default=None, help="vector env rows (None: the config's num_envs)")
    p.add_argument("--vec-env", default=None, help="native, dummy or subproc (None: the config's vec_env, native)")
    p.add_argument("--run-dir", default=None, help="run directory (None: runs/<env>-<algo>-seed<seed>)")
    p.add_argument("--resume", default=None, metavar="DIR", help="continue this run from its last checkpoint")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="override config keys (dotted for nested, YAML literal values)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="env constructor kwargs (e.g. task=balance base=foot), merged over the config's env_kwargs")
    p.add_argument("--residual", default=None, metavar="POLICY",
                   help="learn a residual on top of this controller (e.g. balance, pid)")
    p.add_argument("--residual-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="policy kwargs of the --residual controller")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: envs in this process; ray: --workers Ray actors, each a native vector env")
    p.add_argument("--workers", type=int, default=None, help="Ray env workers (None: one per CPU, at most num_envs)")
    p.add_argument("--address", default=None, help="join this Ray cluster (auto or HOST:PORT) instead of starting one")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_train, command_line=None)
