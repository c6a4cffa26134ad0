"""Argument helpers shared by the ``biped`` subcommands: ``key=value`` pairs, env checks, JSON output, cameras."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any, Sequence

import yaml


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description as written, and every option's default after its help."""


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
            raise SystemExit(f"error: {what} {pair!r}: value is not a YAML scalar ({exc})")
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
