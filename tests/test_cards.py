"""The generated documentation pages equal what their generators write now (the env cards from the committed
baselines.json, the model cards, the CLI reference), and the generators' parts behave."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import biped_envs
from biped_envs import cards

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _compare(written: list[Path], committed: Path, command: str) -> None:
    stale = [p.name for p in written if p.suffix == ".md" and p.read_text() != (committed / p.name).read_text()]
    assert not stale, f"stale generated pages {stale}: regenerate with `{command}`"


def test_env_cards_are_current(tmp_path):
    (tmp_path / cards.BASELINES_FILE).write_text((DOCS / "envs" / cards.BASELINES_FILE).read_text())
    written = cards.generate(tmp_path)
    assert len(written) == len(biped_envs.ENV_IDS) + 1
    _compare(written, DOCS / "envs", "python -m biped_envs.cards --out docs/envs")


def test_model_cards_are_current(tmp_path):
    from agents import cards as model_cards

    written = model_cards.generate(tmp_path)
    assert len(written) == len(model_cards.shipped_agents()) + 1
    _compare(written, DOCS / "agents", "python -m agents.cards --out docs/agents")


def test_cli_reference_is_current():
    from agents import cli_reference

    assert cli_reference.reference_page() == (DOCS / "cli.md").read_text(), \
        "stale docs/cli.md: regenerate with `python -m agents.cli_reference --out docs/cli.md`"


def test_every_observation_block_of_every_env_is_documented():
    assert cards.undocumented_blocks() == {}


def test_baselines_cover_every_env_with_a_baseline_policy():
    data = json.loads((DOCS / "envs" / cards.BASELINES_FILE).read_text())
    assert set(data) == set(cards.BASELINE_POLICIES) <= set(biped_envs.ENV_IDS)
    for env_id, entry in data.items():
        assert entry["policy"] == cards.BASELINE_POLICIES[env_id]
        assert entry["command"] == cards.baseline_command(env_id)
        assert [e["seed"] for e in entry["per_episode"]] == list(range(cards.BASELINE_SEED,
                                                                      cards.BASELINE_SEED + cards.BASELINE_EPISODES))


@pytest.mark.parametrize("env_id, slug", [("biped_envs/AnklePrototype-v0", "ankle-prototype-v0"),
                                          ("biped_envs/HOAP3Walk-v0", "hoap3-walk-v0"),
                                          ("biped_envs/TEOBalance-v0", "teo-balance-v0")])
def test_env_slug(env_id, slug):
    assert cards.env_slug(env_id) == slug


def test_rst_to_markdown():
    text = cards.rst_to_markdown("See :class:`~biped_envs.core.BatchCore` and ``x``::\n\n    a = 1\n\nEnd.")
    assert text == "See `BatchCore` and `x`:\n\n```text\na = 1\n```\n\nEnd.\n"


def test_yaml_comments(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("a: 1  # the a\nsection:\n  b: 2   # the b\n         # continued\n  c: 3\n")
    assert cards.yaml_comments(path) == {"a": "the a", "section.b": "the b continued"}


def test_arguments_come_from_the_validation_code():
    task = cards._default_task("biped_envs/TEOBalance-v0")
    rows = {a.name: a for a in cards.task_arguments("biped_envs/TEOBalance-v0", task, {})}
    task.close()
    assert set(rows) == set(task.KWARGS)
    assert rows["upper_body"].default == "`'rigid'`"
    assert rows["upper_body"].allowed == "one of 'rigid', 'trunk_joints', 'articulated', 'none'"
    assert rows["reset_noise_deg"].allowed == "real number; ≥ 0.0"
    assert rows["pushes"].allowed == "bool"


def test_requirements_are_found_and_probed_in_their_context():
    task = cards._default_task("biped_envs/HOAP3Walk-v0")
    rows = {a.name: a for a in cards.task_arguments("biped_envs/HOAP3Walk-v0", task, {})}
    task.close()
    assert rows["emulator_control"].requires == "torso='emulator'"
    assert rows["emulator_control"].allowed == "one of 'trajectory', 'policy'"
    assert rows["arm_swing_deg"].requires == "upper_body_motion='gait'"
    assert rows["arm_swing_deg"].default == "`20`"   # the robot's gait amplitude where the requirement holds
