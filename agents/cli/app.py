"""The ``biped`` command line: the subcommands (``cmd_*``), their parsers (``_add_*``, :data:`COMMANDS`) and
:func:`main`. The help texts are for users; ``docs/cli.md`` is generated from them (:mod:`agents.cli_reference`).
"""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path
from typing import Any, Sequence

from .args import (POLICY_HELP, WIDTH, add_command, camera_arg, check_env, fail, package_version, parse_pairs,
                   positive_float_arg, push_time_arg, video_size_arg, write_json)
from .train import add_train_command

DEFAULT_ENV = "biped_envs/AnklePrototype-v0"
DEFAULT_POLICY = "model-matching"
#: ``--video-fps`` / ``--video-size`` defaults: :data:`biped_envs.video.DEFAULT_FPS` / ``DEFAULT_SIZE`` (written out so
#: that the parser does not import the renderer; a test checks they agree)
VIDEO_FPS = 30.0
VIDEO_SIZE = "640x480"

DESCRIPTION = textwrap.fill(
    "ZMP-aware balance and gait environments for bipeds on MuJoCo: list them, score and compare policies "
    "(controllers, shipped agents, your own stable-baselines3 models), train agents, render, benchmark, and "
    "reproduce the experiments of the source documents.", WIDTH)
EPILOG = """examples:
  biped list
  biped eval --env biped_envs/AnklePrototype-v0 --policy model-matching --episodes 5
  biped eval --env biped_envs/TEOWalk-v0 --policy zmp-preview --episodes 1 --video walk.mp4
  biped compare --env biped_envs/AnklePrototype-v0 --policies "pid,model-matching,ppo-ankle" --episodes 10
  biped train --env biped_envs/AnklePrototype-v0 --algo ppo --run-dir runs/ppo-ankle
  biped reproduce thesis-sip --out out/thesis-sip

'biped COMMAND --help' describes a command's options."""


def _policy_setup(args: argparse.Namespace) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """Check ``--env`` / ``--policy``; return (policy factory, env kwargs, policy kwargs)."""
    from ..controllers.registry import controller_names
    from ..registry import is_known_policy, make_policy
    from ..rl.artifact import ZOO

    check_env(args.env)
    if not is_known_policy(args.policy):
        raise SystemExit(f"error: --policy {args.policy!r} is not known; choose a controller "
                         f"({', '.join(controller_names())}), a shipped agent ({', '.join(ZOO)}) or sb3:PATH "
                         "(a biped train run directory or a stable-baselines3 model .zip)")
    env_kwargs = parse_pairs(args.env_kwargs, "--env-kwargs")
    policy_kwargs = parse_pairs(args.policy_kwargs, "--policy-kwargs")
    return (lambda env: make_policy(args.policy, env, **policy_kwargs)), env_kwargs, policy_kwargs


def cmd_list(args: argparse.Namespace) -> int:
    import biped_envs

    from ..controllers.registry import CONTROLLERS, controller_names
    from ..experiments.reproduce import EXPERIMENTS
    from ..rl.artifact import ZOO

    print("environments:")
    for env_id, (_, text) in biped_envs.ENV_IDS.items():
        print(f"  {env_id:<34} {text}")
    print("policies:")
    for name in controller_names():
        envs = CONTROLLERS[name][1]
        print(f"  {name:<16} {', '.join(envs) if envs else 'every env'}")
    print("shipped agents (agents/zoo; any training run or SB3 model .zip works as sb3:PATH):")
    for name, (_, env_id) in ZOO.items():
        print(f"  {name:<16} {env_id}")
    print("experiments (biped reproduce):")
    for name, (_, text) in EXPERIMENTS.items():
        print(f"  {name:<20} {text}")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    from ..evaluate import evaluate, format_metrics
    from ..experiments.plots import plot_tracking_and_zmp

    factory, env_kwargs, policy_kwargs = _policy_setup(args)
    try:
        out = evaluate(args.env, factory, args.episodes,
                       seed=args.seed, num_envs=args.num_envs, env_kwargs=env_kwargs, progress=not args.quiet,
                       video=args.video, video_camera=args.video_camera, video_overlay=args.video_overlay,
                       video_fps=args.video_fps, video_size=args.video_size)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise fail(exc) from None
    result = out["result"]
    result["policy"] = args.policy
    result["policy_kwargs"] = policy_kwargs
    print(format_metrics(result))
    if args.video:
        print(f"wrote {result['video']} ({result['video_frames']} frames at {result['video_fps']:g} fps)")
    write_json(args.json, result)
    if args.plot and out["traces"]:
        import gymnasium as gym
        env = gym.make(args.env, **env_kwargs)
        task = env.unwrapped.task
        sole = task.spec.feet[0] if len(task.spec.feet) == 1 else None
        path = plot_tracking_and_zmp(out["traces"][0].arrays(), task.spec.joints, sole, args.plot,
                                     title=f"{args.env} — {args.policy} (seed {args.seed})")
        env.close()
        print(f"wrote {path}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from ..experiments.bench import format_table, run_bench

    check_env(args.env)
    try:
        num_envs = [int(v) for v in args.num_envs.split(",") if v.strip()]
    except ValueError:
        raise SystemExit(f"error: --num-envs expects comma-separated integers, got {args.num_envs!r}") from None
    kwargs = {}
    if args.steps is not None:
        kwargs["steps"] = args.steps
    if args.modes:
        kwargs["modes"] = args.modes.split(",")
    try:
        result = run_bench(args.env, num_envs, env_kwargs=parse_pairs(args.env_kwargs, "--env-kwargs"),
                           progress=not args.quiet, **kwargs)
    except ValueError as exc:
        raise fail(exc) from None
    print(format_table(result))
    write_json(args.json, result)
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    """Render an env's reset state, after ``--steps`` steps holding the task's ``nominal_action`` (TEO's
    nominal stance) or the zero action, to a PNG."""
    import gymnasium as gym
    import imageio.v3 as iio
    import numpy as np

    check_env(args.env)
    env_kwargs = parse_pairs(args.env_kwargs, "--env-kwargs")
    width, height = args.size
    try:
        env = gym.make(args.env, render_mode="rgb_array", width=width, height=height,
                       render_camera=args.camera, render_overlay=args.overlay, **env_kwargs)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise fail(exc) from None
    try:
        env.reset(seed=args.seed)
        hold = getattr(env.unwrapped.task, "nominal_action", np.zeros(env.action_space.shape))
        for _ in range(args.steps):
            env.step(hold)
        frame = env.render()
    except RuntimeError as exc:  # no OpenGL context (the renderer is made on the first render)
        raise fail(exc) from None
    finally:
        env.close()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(args.out, frame)
    print(f"wrote {args.out}")
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from ..experiments.reproduce import EXPERIMENTS

    if args.name not in EXPERIMENTS:
        raise SystemExit(f"error: experiment {args.name!r} is not known; choose one of {', '.join(EXPERIMENTS)}")
    runner = EXPERIMENTS[args.name][0]
    extra = {}
    for flag, key in (("--robot", "robot"), ("--com-height", "com_height")):
        if getattr(args, key) is None:
            continue
        if args.name != "paper-torso":
            raise SystemExit(f"error: {flag} applies to paper-torso only (got experiment {args.name!r})")
        extra[key] = getattr(args, key)
    try:
        report = runner(Path(args.out), progress=not args.quiet, **extra)
    except (RuntimeError, ValueError) as exc:
        raise fail(exc) from None
    print(f"wrote {report}")
    return 0


def cmd_push_sweep(args: argparse.Namespace) -> int:
    from ..experiments.push_sweep import format_table, push_sweep

    factory, env_kwargs, policy_kwargs = _policy_setup(args)
    try:
        directions = None if args.directions is None else [d.strip() for d in args.directions.split(",") if d.strip()]
        result = push_sweep(args.env, factory, trials=args.trials, directions=directions,
                            seed=args.seed, push_time=args.push_time, episode_seconds=args.episode_seconds,
                            tol=args.tol, start=args.start, env_kwargs=env_kwargs, progress=not args.quiet)
    except (TypeError, ValueError) as exc:
        raise fail(exc) from None
    result["policy"] = args.policy
    result["policy_kwargs"] = policy_kwargs
    print(format_table(result))
    write_json(args.json, result)
    return 0


def cmd_fall_rate(args: argparse.Namespace) -> int:
    from ..experiments.compare import parse_policy_specs
    from ..experiments.fall_rate import fall_rate_curve, format_table, plot_fall_rate

    check_env(args.env)
    try:
        impulses = [float(v) for v in args.impulses.split(",") if v.strip()]
    except ValueError:
        raise fail(ValueError(f"--impulses={args.impulses!r} must be comma-separated numbers (N s)")) from None
    if args.resume and not args.json:
        raise SystemExit("error: --resume needs --json FILE (the curve to continue)")
    try:
        result = fall_rate_curve(args.env, parse_policy_specs(args.policies), impulses, episodes=args.episodes,
                                 seed=args.seed, num_envs=args.num_envs,
                                 env_kwargs=parse_pairs(args.env_kwargs, "--env-kwargs"), json_path=args.json,
                                 resume=args.resume, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted; the finished cells are in {args.json} (continue with --resume)" if args.json
              else "interrupted")
        return 130
    except (TypeError, ValueError) as exc:
        raise fail(exc) from None
    print(format_table(result))
    if args.json:
        print(f"wrote {args.json}")
    if args.plot:
        print(f"wrote {plot_fall_rate(result, args.plot)}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from biped_envs.config import ConfigError

    from ..experiments.sweep import sweep

    out = args.resume or args.out
    if out is None:
        raise SystemExit("error: --out DIR is required (or --resume DIR)")
    if args.resume and args.out and Path(args.out) != Path(args.resume):
        raise SystemExit("error: --resume DIR continues the sweep in DIR; --out must be the same folder or left out")
    try:
        results = sweep(getattr(args, "sweep", None), out, backend=args.backend, workers=args.workers,
                        address=args.address, resume=bool(args.resume), progress=not args.quiet)
    except KeyboardInterrupt:
        return 130
    except (ConfigError, ValueError, TypeError, RuntimeError) as exc:
        raise fail(exc) from None
    print(f"wrote {out}/results.json, results.csv, results.md ({len(results['cells'])} cells) and the plots")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from ..experiments.compare import compare, markdown_table, parse_policy_specs, plot_overlay

    check_env(args.env)
    try:
        specs = parse_policy_specs(args.policies)
        push_kwargs: dict[str, Any] = {"trials": args.trials}
        result, traces = compare(args.env, specs, args.episodes, seed=args.seed, num_envs=args.num_envs,
                                 env_kwargs=parse_pairs(args.env_kwargs, "--env-kwargs"), push=args.push_sweep,
                                 push_kwargs=push_kwargs, progress=not args.quiet)
    except (TypeError, ValueError) as exc:
        raise fail(exc) from None
    table = markdown_table(result)
    print(table)
    write_json(args.json, result)
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(table)
        print(f"wrote {args.markdown}")
    if args.plot and traces:
        path = plot_overlay(traces, args.plot, title=f"{args.env}, first episode (seed {args.seed})")
        print(f"wrote {path}")
    return 0


def _add_list(sub: Any) -> None:
    p = add_command(sub, "list", "list the environments, policies, shipped agents and experiments",
                    examples=["biped list"])
    p.set_defaults(func=cmd_list)


def _add_policy_options(p: argparse.ArgumentParser, env: str, policy: str) -> None:
    """``--env``, ``--policy``, ``--policy-kwargs``, ``--env-kwargs`` of the commands that score one policy."""
    p.add_argument("--env", default=env, help="environment id (see biped list)")
    p.add_argument("--policy", default=policy, help=POLICY_HELP)
    p.add_argument("--policy-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="policy options (a controller's gains; vecnormalize=FILE for an SB3 model .zip)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="env constructor kwargs")


def _add_eval(sub: Any) -> None:
    p = add_command(sub, "eval", "score a policy on an environment (episode i from seed + i)", examples=[
        "biped eval --env biped_envs/AnklePrototype-v0 --policy model-matching --episodes 5 --seed 0",
        "biped eval --env biped_envs/HOAP3Walk-v0 --policy zmp-preview --episodes 2 --env-kwargs steps=4",
        "biped eval --env biped_envs/TEOBalance-v0 --policy balance --episodes 1 --video teo.mp4",
        "biped eval --env biped_envs/AnklePrototype-v0 --policy sb3:my_ppo/model.zip"])
    _add_policy_options(p, DEFAULT_ENV, DEFAULT_POLICY)
    p.add_argument("--episodes", type=int, default=5, help="episodes; episode i is seeded seed + i")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--num-envs", type=int, default=1, help="episodes run at once on the native vector env")
    p.add_argument("--json", default=None, help="write the result JSON here")
    p.add_argument("--plot", default=None, help="write the first episode's figure here (PNG)")
    p.add_argument("--video", default=None, metavar="PATH.mp4",
                   help="record the first episode headless to this MP4 (needs imageio-ffmpeg)")
    p.add_argument("--video-camera", type=camera_arg, default=None,
                   help="camera name or id for --video (None: the model's default, 'track')")
    p.add_argument("--video-overlay", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the ZMP, support polygon and CoM in the video")
    p.add_argument("--video-fps", type=positive_float_arg, default=VIDEO_FPS,
                   help="frames per second of simulation time; a frame is rendered only when one is due")
    p.add_argument("--video-size", type=video_size_arg, default=VIDEO_SIZE, metavar="WxH",
                   help="video width x height in pixels (at most the model's offscreen buffer)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_eval)


def _add_compare(sub: Any) -> None:
    p = add_command(sub, "compare", "score several policies on the same seeds: table, JSON, overlay plot", examples=[
        'biped compare --env biped_envs/AnklePrototype-v0 --policies "pid,model-matching[variant=thesis],ppo-ankle" '
        "--episodes 10 --json cmp.json --markdown cmp.md --plot cmp.png",
        'biped compare --env biped_envs/TEOWalk-v0 --policies "zmp-preview" --episodes 2'])
    p.add_argument("--env", default=DEFAULT_ENV, help="environment id (see biped list)")
    p.add_argument("--policies", required=True,
                   help="comma-separated policies, each as --policy of biped eval takes it, with its options in "
                        "brackets: controller[key=value,...], a shipped agent, sb3:PATH, "
                        "sb3:MODEL.zip[vecnormalize=FILE]")
    p.add_argument("--episodes", type=int, default=5, help="episodes per policy (episode i from seed + i)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--num-envs", type=int, default=1, help="native vector env rows (results do not depend on it)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="env kwargs")
    p.add_argument("--json", help="write the result JSON here")
    p.add_argument("--markdown", help="write the markdown table here")
    p.add_argument("--plot", help="overlay of the first episode (PNG)")
    p.add_argument("--push-sweep", action="store_true", help="add the largest recoverable push per direction")
    p.add_argument("--trials", type=int, default=3, help="push-sweep trials per impulse")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_compare)


def _add_push_sweep(sub: Any) -> None:
    p = add_command(sub, "push-sweep", "find the largest recoverable push per direction, against the ankle-only "
                    "bound (TEO, pendulums); walking envs at seeded gait phases", examples=[
                        "biped push-sweep --env biped_envs/TEOBalance-v0 --policy balance --trials 3 "
                        "--json sweep.json",
                        "biped push-sweep --env biped_envs/HOAP3Walk-v0 --policy zmp-preview --push-time 3,12"])
    _add_policy_options(p, "biped_envs/TEOBalance-v0", "balance")
    p.add_argument("--trials", type=int, default=3, help="seeded trials that must all recover (K)")
    p.add_argument("--directions", default=None,
                   help="comma-separated +x,-x,+y,-y or angles in deg (None: the env's, +-x for the double pendulum)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first trial")
    p.add_argument("--push-time", type=push_time_arg, default=1.0, metavar="T|LOW,HIGH",
                   help="s after reset, or a range from which each trial draws its time (seed + k)")
    p.add_argument("--episode-seconds", type=float, default=None,
                   help="trial length (s; None: 4 s, a walking env's whole plan)")
    p.add_argument("--tol", type=float, default=0.25, help="bisection stops at this bracket width (N s)")
    p.add_argument("--start", type=float, default=None,
                   help="first upper bracket (N s; None: 2 x the largest bound)")
    p.add_argument("--json", default=None, help="write the result JSON here")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_push_sweep)


def _add_fall_rate(sub: Any) -> None:
    p = add_command(sub, "fall-rate", "fall rate against push size: random pushes every 2-4 s at several impulses, "
                    "per policy (table, JSON, plot; resumable)", examples=[
                        'biped fall-rate --env biped_envs/HOAP3Walk-v0 --policies "zmp-preview,zmp-preview[step_'
                        'adjustment=false]" --impulses 0.5,1,1.5,2 --episodes 20 --num-envs 20 --json fr.json '
                        "--plot fr.png"])
    p.add_argument("--env", default="biped_envs/HOAP3Walk-v0", help="environment id (see biped list)")
    p.add_argument("--policies", required=True, help="comma-separated policies, as biped compare takes them")
    p.add_argument("--impulses", default="0.5,1,1.5,2", help="comma-separated impulses (N s), increasing")
    p.add_argument("--episodes", type=int, default=20, help="episodes per cell (episode i from seed + i)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--num-envs", type=int, default=1, help="native vector env rows (results do not depend on it)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE",
                   help="env kwargs (pushes and push_impulse are the command's)")
    p.add_argument("--json", default=None, help="write the curve here (rewritten after every cell)")
    p.add_argument("--resume", action="store_true", help="keep the finished cells of --json and run the rest")
    p.add_argument("--plot", default=None, help="write the fall-rate plot here (PNG)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_fall_rate)


def _add_sweep(sub: Any) -> None:
    p = add_command(sub, "sweep", "grid or random search over env kwargs x policies x seeds (local processes or "
                    "Ray)", examples=["biped sweep sweep.yaml --backend local --workers 2 --out out/sweep",
                                      "biped sweep --resume out/sweep"])
    p.add_argument("sweep", nargs="?", default=argparse.SUPPRESS,
                   help="sweep YAML (env, policies, seeds, episodes, grid | random); optional with --resume")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: a process pool; ray: a local Ray instance, or the cluster of --address")
    p.add_argument("--address", default=None, help="join this Ray cluster (auto or HOST:PORT) instead of starting one")
    p.add_argument("--workers", type=int, default=None, help="worker processes / Ray CPUs (None: all CPUs)")
    p.add_argument("--out", default=None, help="output folder")
    p.add_argument("--resume", default=None, metavar="DIR", help="finish the interrupted sweep in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)


def _add_reproduce(sub: Any) -> None:
    p = add_command(sub, "reproduce", "rerun an experiment of the source documents and write a report", examples=[
        "biped reproduce thesis-sip --out out/thesis-sip",
        "biped reproduce thesis-hoap3-walk --out out/thesis-hoap3-walk",
        "biped reproduce paper-torso --out out/paper-torso --robot teo"])
    p.add_argument("name", help="experiment name (see biped list)")
    p.add_argument("--out", default="out", help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--robot", choices=("hoap3", "teo"), default=None,
                   help="paper-torso only: the walking robot (default hoap3)")
    p.add_argument("--com-height", type=float, default=None, metavar="M",
                   help="paper-torso only: the walks' CoM height in m (default HOAP-3 the thesis walk's, "
                        "0.28; TEO its env's)")
    p.set_defaults(func=cmd_reproduce)


def _add_snapshot(sub: Any) -> None:
    p = add_command(sub, "snapshot", "render an environment's state to a PNG", examples=[
        "biped snapshot --env biped_envs/TEOBalance-v0 --camera side --out teo_side.png"])
    p.add_argument("--env", default=DEFAULT_ENV, help="environment id (see biped list)")
    p.add_argument("--out", default="snapshot.png", help="PNG path")
    p.add_argument("--camera", type=camera_arg, default=None,
                   help="camera name or id (None: the model's default, 'track'; also 'side', 'front')")
    p.add_argument("--size", type=video_size_arg, default="960x720", metavar="WxH",
                   help="width x height in pixels (at most the model's offscreen buffer)")
    p.add_argument("--overlay", action=argparse.BooleanOptionalAction, default=False,
                   help="draw the ZMP, support polygon and CoM")
    p.add_argument("--seed", type=int, default=0, help="reset seed")
    p.add_argument("--steps", type=int, default=0,
                   help="steps holding the nominal (else zero) action before the snapshot")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="env constructor kwargs")
    p.set_defaults(func=cmd_snapshot)


def _add_bench(sub: Any) -> None:
    p = add_command(sub, "bench", "measure steps/s: single env, Sync/Async vector, native vector, raw physics",
                    examples=["biped bench --env biped_envs/AnklePrototype-v0 --num-envs 1,16,64 --json bench.json"])
    p.add_argument("--env", default=DEFAULT_ENV, help="registered env id")
    p.add_argument("--num-envs", default="1,16,64", help="comma-separated N values")
    p.add_argument("--steps", type=int, default=None,
                   help="step() calls per timed run (None: from configs/benchmarks/default.yaml)")
    p.add_argument("--modes", default=None, help="comma-separated subset of single,physics1,sync,async,"
                   "native,physics,physics_step and, for the walking envs, the pattern-generator timings "
                   "preview_tick,pattern_tick (None: all but the gait timings)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="env kwargs")
    p.add_argument("--json", default=None, help="write the result JSON here (None: no file)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_bench)


#: the subcommands, in the order ``biped --help`` lists them
COMMANDS = (_add_list, _add_eval, _add_compare, _add_push_sweep, _add_fall_rate, _add_sweep, add_train_command,
            _add_reproduce, _add_snapshot, _add_bench)


def build_parser() -> argparse.ArgumentParser:
    """The ``biped`` parser with every subcommand of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(prog="biped", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=package_version(),
                        help="print the installed biped-envs version and exit")
    sub = parser.add_subparsers(dest="command", required=True, title="commands")
    for add in COMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``biped`` with the arguments ``argv`` (None: the command line's); return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    return args.func(args)

