"""The ``biped`` command line end to end (small runs), and the light import of biped_envs."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from agents.cli import main
from agents.cli.args import parse_pairs


def test_import_biped_envs_does_not_import_torch_or_sb3():
    code = ("import sys, biped_envs, gymnasium as gym; gym.make('biped_envs/AnklePrototype-v0');"
            "print('torch' in sys.modules, 'stable_baselines3' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_parse_pairs_yaml_scalars():
    assert parse_pairs(["a=1.5", "b=true", "c=foot", "d=3"], "--x") == {"a": 1.5, "b": True, "c": "foot", "d": 3}
    with pytest.raises(SystemExit, match="key=value"):
        parse_pairs(["oops"], "--env-kwargs")


def test_list(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "biped_envs/AnklePrototype-v0" in out and "model-matching" in out and "thesis-sip" in out


def test_eval_writes_json_and_plot(tmp_path, capsys):
    js, png = tmp_path / "r.json", tmp_path / "r.png"
    assert main(["eval", "--env", "biped_envs/AnklePrototype-v0", "--policy", "model-matching",
                 "--episodes", "2", "--num-envs", "2", "--env-kwargs", "episode_seconds=2",
                 "--json", str(js), "--plot", str(png), "--quiet"]) == 0
    data = json.loads(js.read_text())
    assert set(data) >= {"env", "policy", "seed", "episodes", "metrics", "per_episode", "versions"}
    for key in ("return_mean", "return_std", "episode_length_mean", "fall_rate", "tracking_rms_deg",
                "tracking_max_deg", "zmp_margin_min_mm"):
        assert key in data["metrics"]
    assert data["episodes"] == 2 and data["metrics"]["episode_length_mean"] == 200
    assert png.stat().st_size > 10_000
    assert "tracking_rms_deg" in capsys.readouterr().out


def test_eval_results_do_not_depend_on_num_envs(tmp_path):
    runs = []
    for n in (1, 3):
        js = tmp_path / f"{n}.json"
        main(["eval", "--env", "biped_envs/DoublePendulum-v0", "--policy", "pid", "--episodes", "3",
              "--num-envs", str(n), "--env-kwargs", "episode_seconds=0.5", "task=balance", "--json", str(js), "--quiet"])
        runs.append(json.loads(js.read_text())["per_episode"])
    assert runs[0] == runs[1]


@pytest.mark.parametrize("argv, message", [
    (["eval", "--env", "nope/Nope-v0"], "not registered"),
    (["eval", "--policy", "nope"], "not known"),
    (["eval", "--env-kwargs", "mass=-1", "--episodes", "1"], "mass"),
    (["bench", "--num-envs", "a,b"], "comma-separated"),
    (["reproduce", "nope"], "not known"),
    (["reproduce", "thesis-sip", "--com-height", "0.28"], "--com-height applies to paper-torso only"),
    (["reproduce", "paper-torso", "--com-height", "-0.1"], "com_height=-0.1"),
])
def test_cli_bad_input_is_a_clear_error(argv, message, capsys):
    with pytest.raises(SystemExit, match=message):
        main(argv + ["--quiet"] if argv[0] != "reproduce" else argv)


@pytest.mark.slow
def test_reproduce_thesis_sip(tmp_path):
    assert main(["reproduce", "thesis-sip", "--out", str(tmp_path), "--quiet"]) == 0
    data = json.loads((tmp_path / "results.json").read_text())
    m = data["metrics"]
    corrected = m["model-matching (corrected)"]["tracking_rms_deg"]["ankle_pitch"]
    thesis = m["model-matching (thesis, a = 0.8)"]["tracking_rms_deg"]["ankle_pitch"]
    assert corrected < thesis
    assert (tmp_path / "report.md").read_text().startswith("# Reproduction")
    assert len(list(tmp_path.glob("*.png"))) == 4


@pytest.mark.slow  # ~1 min: LQR and PID runs of the whole experiment. Default tier: the same eigenvalues and A, B in
# test_pendulum_models.py (test_dip_open_loop_eigenvalues, test_dip_linearization_matches_linear_model) and the
# reproduce command end to end in test_reproduce_thesis_sip.
def test_reproduce_thesis_dip_eigenvalues(tmp_path):
    assert main(["reproduce", "thesis-dip", "--out", str(tmp_path), "--quiet"]) == 0
    eig = json.loads((tmp_path / "results.json").read_text())["metrics"]["eigenvalues"]
    assert eig["max_rel_error_vs_published"] < 0.01
    assert eig["A_rel_error"] < 1e-3 and eig["B_rel_error"] < 1e-3


def test_eval_teo_balance_with_plot(tmp_path):
    png, js = tmp_path / "teo.png", tmp_path / "teo.json"
    assert main(["eval", "--env", "biped_envs/TEOBalance-v0", "--policy", "balance", "--episodes", "2",
                 "--num-envs", "2", "--env-kwargs", "episode_seconds=1", "--json", str(js), "--plot", str(png),
                 "--quiet"]) == 0
    data = json.loads(js.read_text())
    assert data["metrics"]["fall_rate"] == 0.0 and data["metrics"]["zmp_margin_min_mm"] > 0
    assert png.stat().st_size > 10_000
