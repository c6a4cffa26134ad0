"""The dependency bounds are complete and documented: every requirement has a lower bound (the version
``.ci/oldest`` installs) and an upper bound, and docs/install.md states each lower bound."""

from __future__ import annotations

import importlib.util
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _lower_bounds_module():
    spec = importlib.util.spec_from_file_location("lower_bounds", ROOT / ".ci" / "lower_bounds.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_requirement_has_both_bounds():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = project["dependencies"] + [r for extra in project["optional-dependencies"].values() for r in extra]
    for requirement in requirements:
        assert ">=" in requirement and "<" in requirement.replace("<=", ""), requirement


def test_oldest_constraints_pin_every_dependency_at_its_lower_bound():
    pins = _lower_bounds_module().lower_bounds(ROOT / "pyproject.toml", ["dev", "ray"])
    assert pins["mujoco"] == "3.17" and pins["torch"] == "2.13" and pins["gymnasium"] == "1.1"
    install = (ROOT / "docs" / "install.md").read_text()
    for name, version in pins.items():
        assert f"≥ {version}" in install, (name, version)


def test_a_requirement_without_a_lower_bound_is_refused(tmp_path):
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text('[project]\ndependencies = ["numpy<3"]\n[project.optional-dependencies]\n')
    module = _lower_bounds_module()
    try:
        module.lower_bounds(pyproject, [])
    except SystemExit as exc:
        assert "numpy<3" in str(exc) and "lower bound" in str(exc)
    else:
        raise AssertionError("a requirement without >= was accepted")
