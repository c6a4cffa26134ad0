"""The documentation site builds: ``mkdocs build --strict`` (every page, the API reference and the generated cards,
no warning), one card per registered env id and per shipped agent, each listed in the nav."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import biped_envs
from biped_envs.cards import env_slug

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
ZOO = ROOT / "agents" / "zoo"


def shipped_agent_names() -> list[str]:
    return sorted(p.name for p in ZOO.iterdir() if (p / "config.yaml").is_file())


def nav_files(nav: object) -> list[str]:
    """Every page path of the mkdocs.yml nav (nested sections flattened)."""
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, list):
        return [f for item in nav for f in nav_files(item)]
    if isinstance(nav, dict):
        return [f for value in nav.values() for f in nav_files(value)]
    return []


def load_mkdocs_yml() -> dict:
    class Loader(yaml.SafeLoader):   # mkdocs.yml may hold !ENV / !!python tags: read them as plain values
        pass

    Loader.add_multi_constructor("", lambda loader, suffix, node: None)
    return yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=Loader)


def test_one_card_per_registered_env_and_per_shipped_agent():
    envs = sorted(p.stem for p in (DOCS / "envs").glob("*.md") if p.stem != "index")
    assert envs == sorted(env_slug(e) for e in biped_envs.ENV_IDS)
    agents = sorted(p.stem for p in (DOCS / "agents").glob("*.md") if p.stem != "index")
    assert agents == shipped_agent_names()
    for slug in envs:
        assert (DOCS / "images" / "envs" / f"{slug}.png").is_file(), f"{slug}: python -m biped_envs.cards --renders"
    for name in agents:
        assert (DOCS / "images" / "agents" / f"{name}.png").is_file(), f"{name}: python -m agents.cards --figures"


def test_every_generated_card_is_in_the_nav():
    nav = set(nav_files(load_mkdocs_yml()["nav"]))
    expected = ({f"envs/{env_slug(e)}.md" for e in biped_envs.ENV_IDS}
                | {f"agents/{a}.md" for a in shipped_agent_names()})
    expected |= {"envs/index.md", "agents/index.md", "cli.md"}
    missing = sorted(expected - nav)
    assert not missing, f"add these pages to the nav of mkdocs.yml: {missing}"
    for page in nav:
        assert (DOCS / page).is_file(), f"mkdocs.yml's nav names a missing page {page}"


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None,
                    reason="mkdocs is not installed (pip install -e '.[docs]')")
def test_mkdocs_build_strict(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    site = tmp_path / "site"
    for page in ["envs/index.html", "agents/index.html", "cli/index.html", "api/policy/index.html"]:
        assert (site / page).is_file(), page
    policy = (site / "api" / "policy" / "index.html").read_text()
    assert 'id="agents.policy.Policy"' in policy   # the ::: agents.policy block still resolves
