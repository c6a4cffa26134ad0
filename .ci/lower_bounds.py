"""Print a pip constraints file pinning every dependency of pyproject.toml (the extras named on the command line
included) to its lower bound: the oldest versions the project declares to work with (used by ``.ci/oldest``)."""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

_REQUIREMENT = re.compile(r"^\s*([A-Za-z0-9_.\-]+)\s*(?:\[[^\]]*\])?\s*(.*)$")
_LOWER = re.compile(r">=\s*([0-9][0-9A-Za-z.]*)")


def lower_bounds(pyproject: Path, extras: list[str]) -> dict[str, str]:
    project = tomllib.loads(pyproject.read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in extras:
        if extra not in project["optional-dependencies"]:
            raise SystemExit(f"extra {extra!r} is not in {pyproject}: "
                             f"allowed {sorted(project['optional-dependencies'])}")
        requirements += project["optional-dependencies"][extra]
    pins: dict[str, str] = {}
    for requirement in requirements:
        match = _REQUIREMENT.match(requirement.split(";")[0])
        lower = _LOWER.search(match.group(2)) if match else None
        if lower is None:
            raise SystemExit(f"requirement {requirement!r} has no lower bound (>=): every dependency needs one")
        pins[match.group(1).lower()] = lower.group(1)
    return pins


if __name__ == "__main__":
    root = Path(__file__).resolve().parent.parent
    for name, version in sorted(lower_bounds(root / "pyproject.toml", sys.argv[1:]).items()):
        print(f"{name}=={version}")
