"""YAML configuration files loaded into frozen dataclasses.

Default files live in the repository's top-level ``configs/`` folder, installed as the
package ``biped_envs.configs`` (see ``pyproject.toml``). A file is found by its name
relative to that folder (``"envs/ankle_prototype.yaml"``) or by a filesystem path.
Unknown keys are rejected with the key's name and the allowed ones.
"""

from __future__ import annotations

import dataclasses
import os
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration file is missing, unreadable, malformed or has unknown keys."""


def config_path(name: str | os.PathLike) -> Path:
    """Resolve ``name``: an existing filesystem path, or a file inside the default configs."""
    path = Path(name)
    if path.is_file():
        return path
    packaged = resources.files("biped_envs.configs").joinpath(str(name))
    if packaged.is_file():
        return Path(str(packaged))
    raise ConfigError(f"config file {str(name)!r} not found (neither a path nor a default config)")


def load_yaml(name: str | os.PathLike) -> dict[str, Any]:
    """Load a YAML mapping; raise ``ConfigError`` naming the file if it is not one."""
    path = config_path(name)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {str(path)!r} is not valid YAML: {exc}") from exc
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"config file {str(path)!r} must hold a mapping, got {type(data).__name__}")
    return data


class ConfigSource:
    """An in-memory configuration (e.g. a section split off a larger file) with a label for messages."""

    def __init__(self, data: Mapping[str, Any], label: str):
        self.data = dict(data)
        self.label = label

    def __str__(self) -> str:
        return self.label


def read_config(source: "str | os.PathLike | ConfigSource") -> tuple[dict[str, Any], str]:
    """(mapping, label) of a config file name/path or an in-memory :class:`ConfigSource`."""
    if isinstance(source, ConfigSource):
        return dict(source.data), source.label
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"config={source!r} must be a path string")
    return load_yaml(source), str(source)


def section(cls: type[T], data: dict[str, Any], key: str, where: str,
            overrides: Mapping[str, Any] | None = None) -> T:
    """Pop ``data[key]`` (a mapping, lists read as tuples) into dataclass ``cls``, ``overrides`` on top."""
    raw = data.pop(key, {}) or {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: {key} must be a mapping")
    raw = {k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()}
    raw.update(overrides or {})
    try:
        return from_mapping(cls, raw, f"{where}:{key}")
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}:{key}: {exc}") from exc


def number_table(data: dict[str, Any], key: str, allowed: tuple[str, ...], where: str) -> dict[str, float]:
    """Pop ``data[key]``: a mapping with exactly the keys ``allowed``, each a number (e.g. reward weights)."""
    raw = data.pop(key, None)
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: {key} must be a mapping with keys {', '.join(allowed)}")
    missing = sorted(set(allowed) - set(raw))
    extra = sorted(set(raw) - set(allowed))
    if missing or extra:
        raise ConfigError(f"{where}: {key} has unknown {extra} / missing {missing}; allowed: {', '.join(allowed)}")
    for k, v in raw.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{where}: {key}.{k}={v!r} must be a number")
    return {k: float(v) for k, v in raw.items()}


def from_mapping(cls: type[T], data: Mapping[str, Any], where: str) -> T:
    """Build dataclass ``cls`` from ``data``, rejecting unknown keys and wrong scalar types."""
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(fields))}")
    values = {}
    for key, value in data.items():
        default = fields[key].default
        if isinstance(default, (int, float)) and not isinstance(default, bool):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{where}: {key}={value!r} must be a number")
            value = float(value) if isinstance(default, float) else value
        values[key] = value
    try:
        return cls(**values)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc


def load_section(cls: type[T], name: str | os.PathLike, section: str | None = None) -> T:
    """Load ``cls`` from a YAML file (optionally from one top-level ``section`` of it)."""
    data = load_yaml(name)
    where = str(name)
    if section is not None:
        if section not in data:
            raise ConfigError(f"{where}: missing section {section!r}; present: {', '.join(sorted(data))}")
        data = data[section]
        where = f"{where}:{section}"
        if not isinstance(data, dict):
            raise ConfigError(f"{where} must be a mapping")
    return from_mapping(cls, data, where)
