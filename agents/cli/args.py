"""Argument helpers shared by the ``biped`` subcommands: ``key=value`` pairs, env checks, JSON output, cameras,
video sizes, the package version."""

from __future__ import annotations

import argparse
import json
import math
import textwrap
from pathlib import Path
from typing import Any, Sequence

import yaml


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description and the examples as written, and every option's default after its help."""


#: the width of the descriptions written as paragraphs (argparse keeps them as written)
WIDTH = 100

#: ``--policy`` of the commands that score a policy
POLICY_HELP = ("a controller or a shipped agent (see biped list), or sb3:PATH: a biped train run directory, or a "
               "stable-baselines3 model .zip (PPO, SAC, TD3, A2C or DQN, as model.save wrote it), whose observation "
               "normalizer is the VecNormalize file vecnormalize.pkl beside the .zip if there is one "
               "(--policy-kwargs vecnormalize=FILE names another)")


def add_command(sub: Any, name: str, summary: str, examples: Sequence[str] = (),
                details: str = "") -> argparse.ArgumentParser:
    """Add the subcommand ``name`` to the subparsers ``sub``: ``summary`` is its line in ``biped --help`` and, as a
    sentence, its description, followed by the paragraph ``details`` (wrapped to :data:`WIDTH`); ``examples``
    (command lines) are its epilog."""
    description = summary[0].upper() + summary[1:] + "."
    if details:
        description += "\n\n" + textwrap.fill(details, WIDTH)
    epilog = "examples:\n" + "\n".join(f"  {line}" for line in examples) if examples else None
    return sub.add_parser(name, help=summary, description=description, epilog=epilog, formatter_class=HelpFormatter)


def parse_pairs(pairs: Sequence[str], what: str) -> dict[str, Any]:
    """``key=value`` pairs -> dict, values parsed as YAML scalars (``1.5``, ``true``, ``foot``)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise SystemExit(f"error: {what} expects key=value pairs, got {pair!r}")
        try:
            out[key] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise SystemExit(f"error: {what} {pair!r}: value is not a YAML scalar ({exc})") from None
    return out


def env_ids() -> list[str]:
    """The registered environment ids."""
    import biped_envs
    return list(biped_envs.ENV_IDS)


def check_env(env_id: str) -> None:
    """Exit with the registered ids unless ``env_id`` is one of them."""
    if env_id not in env_ids():
        raise SystemExit(f"error: --env {env_id!r} is not registered; choose one of {', '.join(env_ids())}")


def fail(exc: Exception) -> SystemExit:
    """The exit of a subcommand whose run raised ``exc`` (its message after ``error:``)."""
    return SystemExit(f"error: {exc}")


def write_json(path: str | None, result: dict[str, Any]) -> None:
    """Write ``result`` as indented JSON to ``path`` (parents created), if a path was given."""
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(result, indent=2))
        print(f"wrote {path}")


def camera_arg(value: str) -> str | int:
    """A camera name, or an integer id (-1 = MuJoCo's free camera)."""
    try:
        return int(value)
    except ValueError:
        return value


def video_size_arg(value: str) -> tuple[int, int]:
    """A frame size (``--video-size``, ``snapshot --size``): ``WIDTHxHEIGHT`` -> (width, height) by
    :func:`biped_envs.video.parse_size`, an argparse error otherwise."""
    from biped_envs.video import parse_size

    try:
        return parse_size(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not WIDTHxHEIGHT in positive integers, e.g. 640x480") from None


def push_time_arg(value: str) -> float | tuple[float, float]:
    """``T`` (s) or ``LOW,HIGH`` (a range, 0 <= LOW <= HIGH), an argparse error otherwise."""
    parts = value.split(",")
    try:
        numbers = [float(p) for p in parts]
    except ValueError:
        numbers = []
    valid = all(math.isfinite(v) and v >= 0 for v in numbers) and numbers == sorted(numbers)
    if len(numbers) not in (1, 2) or not valid:
        raise argparse.ArgumentTypeError(f"{value!r} is not a time >= 0 or a range LOW,HIGH with 0 <= LOW <= HIGH")
    return numbers[0] if len(numbers) == 1 else (numbers[0], numbers[1])


def positive_float_arg(value: str) -> float:
    """A finite number > 0 (a rate), an argparse error otherwise."""
    try:
        number = float(value)
    except ValueError:
        number = float("nan")
    if not (number > 0 and number != float("inf")):
        raise argparse.ArgumentTypeError(f"{value!r} is not a positive number")
    return number


def package_version() -> str:
    """``biped-envs X.Y.Z``: the installed distribution's version (else :data:`biped_envs.__version__`)."""
    from importlib import metadata

    try:
        version = metadata.version("biped-envs")
    except metadata.PackageNotFoundError:
        import biped_envs
        version = biped_envs.__version__
    return f"biped-envs {version}"
