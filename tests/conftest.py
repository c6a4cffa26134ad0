"""Shared test set-up.

* Headless rendering: Gymnasium's ``check_env`` renders every declared render mode. Where no
  display is available and EGL is installed, MuJoCo is pointed at EGL (before anything imports
  ``mujoco``'s renderer). An explicit ``MUJOCO_GL`` in the environment always wins.
* ``pendulum_config``: writes a copy of a pendulum platform's packaged task YAML with some keys
  changed (e.g. frequent pushes), for tests that need a custom but valid config file.
"""

from __future__ import annotations

import copy
import ctypes.util
import os
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import pytest
import yaml

from biped_envs.config import merged

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"


def packaged_config(name: str) -> dict[str, Any]:
    """The parsed packaged config ``name`` (e.g. ``"envs/ankle_prototype.yaml"``)."""
    return yaml.safe_load(resources.files("biped_envs.configs").joinpath(name).read_text())


def deep_update(data: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """``data`` with ``changes`` merged in, nested mappings merged key by key (a copy)."""
    return merged(copy.deepcopy(data), changes)


@pytest.fixture
def pendulum_config(tmp_path: Path) -> Callable[..., str]:
    """``write(config_name, changes, drop=()) -> path`` of a modified copy of a packaged config.

    ``drop`` lists dotted keys to delete (``"reward_weights.alive"``).
    """
    def write(config_name: str, changes: dict[str, Any] | None = None, drop: tuple[str, ...] = (),
              filename: str = "config.yaml") -> str:
        data = deep_update(packaged_config(config_name), changes or {})
        for dotted in drop:
            *parents, leaf = dotted.split(".")
            node = data
            for p in parents:
                node = node[p]
            del node[leaf]
        path = tmp_path / filename
        path.write_text(yaml.safe_dump(data))
        return str(path)

    return write
