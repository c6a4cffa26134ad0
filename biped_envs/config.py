"""YAML configuration files loaded into frozen dataclasses.

Default files live in the repository's top-level ``configs/`` folder, installed as the
package ``biped_envs.configs`` (see ``pyproject.toml``). A file is found by its name
relative to that folder (``"envs/ankle_prototype.yaml"``) or by a filesystem path.
Unknown keys are rejected with the key's name and the allowed ones.

One entry point, :func:`load_settings` (``cls``, a file or :class:`ConfigSource`, overrides): nested
dataclass fields read nested mappings, fields declared with ``metadata={"keys": (...)}`` are number
tables with exactly those keys (reward weights), lists become tuples, and overrides (e.g. env or
policy kwargs) replace values at any depth, as nested mappings or dotted names (``"push.impulse"``).
Values are validated once, by the settings classes, whichever source they come from; a wrong type raises
:class:`ConfigTypeError` (a ``TypeError``), any other bad value :class:`ConfigError` (a ``ValueError``).
"""

from __future__ import annotations

import dataclasses
import numbers
import os
import typing
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration file is missing, unreadable, malformed or has unknown keys."""


class ConfigTypeError(ConfigError, TypeError):
    """A configuration value (of a file or an override, e.g. an env kwarg) of the wrong type: a
    :class:`ConfigError` that is also a ``TypeError``, the package's convention for wrong types."""


def _config_error(where: str, exc: Exception) -> ConfigError:
    """``exc`` of a settings class as a :class:`ConfigError` naming ``where`` (a ``TypeError`` stays one)."""
    cls = ConfigTypeError if isinstance(exc, TypeError) else ConfigError
    return cls(f"{where}: {exc}")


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
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ConfigTypeError(f"{where}: {key}={value!r} must be a real number, got {type(value).__name__}")
            if isinstance(default, float):
                value = float(value)
            elif isinstance(value, numbers.Integral):
                value = int(value)
        values[key] = value
    try:
        return cls(**values)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise _config_error(where, exc) from exc


def number_table_field(keys: tuple[str, ...]) -> Any:
    """A dataclass field holding a required number table with exactly ``keys`` (see :func:`load_settings`)."""
    return dataclasses.field(default_factory=dict, metadata={"keys": tuple(keys)})


def section_field(cls: type, required: bool = False) -> Any:
    """A dataclass field holding a nested settings section ``cls`` (defaults when absent unless ``required``)."""
    return dataclasses.field(default_factory=cls, metadata={"required": required})


def nest_overrides(overrides: Mapping[str, Any] | None) -> dict[str, Any]:
    """``{"push.impulse": x, "squat": {"depth": y}}`` -> ``{"push": {"impulse": x}, "squat": {"depth": y}}``."""
    out: dict[str, Any] = {}
    for key, value in (overrides or {}).items():
        *parents, leaf = str(key).split(".")
        node = out
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"override {key!r}: {part} is both a value and a section")
        if isinstance(value, Mapping) and isinstance(node.get(leaf), dict):
            node[leaf] = merged(node[leaf], value)
        else:
            node[leaf] = dict(value) if isinstance(value, Mapping) else value
    return out


def merged(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``top`` on top; mappings present in both are merged key by key."""
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out


def load_settings(cls: type[T], source: "str | os.PathLike | ConfigSource | Mapping[str, Any]",
                  overrides: Mapping[str, Any] | None = None, *, section: str | None = None) -> T:
    """Frozen settings ``cls`` (a dataclass) from a YAML file name/path, a :class:`ConfigSource` or a mapping,
    optionally one top-level ``section`` of it, with ``overrides`` (nested mappings or dotted keys) on top.

    Raises :class:`ConfigError` naming the file, the key and what is allowed (unknown keys, missing
    or extra number-table entries, non-numbers where numbers belong, values the dataclass rejects).
    """
    if isinstance(source, Mapping):
        data, where = dict(source), "<mapping>"
    else:
        data, where = read_config(source)
    if section is not None:
        if section not in data:
            raise ConfigError(f"{where}: missing section {section!r}; present: {', '.join(sorted(data))}")
        data = data[section]
        where = f"{where}:{section}"
        if not isinstance(data, dict):
            raise ConfigError(f"{where} must be a mapping")
    return build_settings(cls, merged(data, nest_overrides(overrides)), where)


def build_settings(cls: type[T], data: Mapping[str, Any], where: str) -> T:
    """Dataclass ``cls`` from a (merged) mapping; nested dataclasses and number tables recursively."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    data = dict(data)
    values: dict[str, Any] = {}
    for name, f in fields.items():
        hint = hints.get(name)
        if "keys" in f.metadata:
            values[name] = number_table(data, name, f.metadata["keys"], where)
        elif isinstance(hint, type) and dataclasses.is_dataclass(hint) and (name in data or f.metadata.get("required")):
            raw = data.pop(name, None)
            if raw is None and f.metadata.get("required"):
                raw = "missing"
            if raw is None:
                raw = {}
            if not isinstance(raw, Mapping):
                allowed = ", ".join(g.name for g in dataclasses.fields(hint))
                raise ConfigError(f"{where}: {name} must be a mapping with keys {allowed}")
            values[name] = build_settings(hint, raw, f"{where}:{name}")
    rest = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
    try:
        return from_mapping(cls, {**rest, **values}, where)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise _config_error(where, exc) from exc
