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
              "--num-envs", str(n), "--env-kwargs", "episode_seconds=0.5", "task=balance", "--json", str(js),
              "--quiet"])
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


# ------------------------------------------------------------------------------------------ help and version
def _top_help(capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


def _subcommands() -> list[str]:
    import argparse

    from agents.cli import build_parser
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return list(sub.choices)


def test_version_prints_the_package_version(capsys):
    import biped_envs
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"biped-envs {biped_envs.__version__}"


def test_every_subcommand_is_listed_with_its_summary_in_the_top_level_help(capsys):
    import re

    out = _top_help(capsys)
    names = _subcommands()
    assert len(names) == 10
    for name in names:
        assert re.search(rf"^    {re.escape(name)} +\S", out, re.M), f"{name} has no summary line in biped --help"


@pytest.mark.parametrize("command", [None, *_subcommands()])
def test_help_texts_are_for_users(command, capsys):
    """No module docstrings (reST roles, double backquotes) and no line continuations in any help; examples."""
    with pytest.raises(SystemExit):
        main(["--help"] if command is None else [command, "--help"])
    out = capsys.readouterr().out
    for internal in ("``", ":mod:", ":func:", ":class:", "\\\n", "  \\", "add_train_command", "agents."):
        assert internal not in out, (command, internal)
    assert "examples:\n  biped " in out


def test_video_defaults_are_the_recorders():
    from agents.cli import app
    from agents.cli.args import video_size_arg
    from biped_envs.video import DEFAULT_FPS, DEFAULT_SIZE

    assert app.VIDEO_FPS == DEFAULT_FPS and video_size_arg(app.VIDEO_SIZE) == DEFAULT_SIZE


@pytest.mark.parametrize("argv, message", [
    (["eval", "--video-size", "640"], "--video-size: '640' is not WIDTHxHEIGHT"),
    (["eval", "--video-size", "0x480"], "--video-size: '0x480' is not WIDTHxHEIGHT"),
    (["eval", "--video-fps", "0"], "--video-fps: '0' is not a positive number"),
    (["eval", "--video-fps", "fast"], "--video-fps: 'fast' is not a positive number"),
    (["snapshot", "--size", "big"], "--size: 'big' is not WIDTHxHEIGHT"),
])
def test_bad_video_options_are_usage_errors(argv, message, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2 and message in capsys.readouterr().err


# -------------------------------------------------------------------------------- rendering that cannot work
NO_GL = "offscreen rendering failed: no OpenGL here (test)"


def _no_offscreen():
    raise RuntimeError(NO_GL)


@pytest.mark.parametrize("argv", [
    ["eval", "--env", "biped_envs/AnklePrototype-v0", "--episodes", "1", "--quiet", "--env-kwargs",
     "episode_seconds=0.1", "--video", "OUT/v.mp4"],
    ["snapshot", "--env", "biped_envs/AnklePrototype-v0", "--out", "OUT/s.png"],
])
def test_a_rendering_runtime_error_is_one_line(argv, tmp_path, monkeypatch):
    """Every command that renders (eval --video, snapshot) exits with the renderer's one line."""
    from biped_envs import gl

    monkeypatch.setattr(gl, "check_offscreen", _no_offscreen)
    with pytest.raises(SystemExit) as info:
        main([a.replace("OUT", str(tmp_path)) for a in argv])
    assert str(info.value) == f"error: {NO_GL}"


def test_snapshot_closes_the_env_when_the_first_render_fails(tmp_path, monkeypatch):
    """The GL context is made on the first render: its RuntimeError is the one line too, and the env is closed."""
    from biped_envs.env import BipedEnv

    closed = []
    monkeypatch.setattr(BipedEnv, "render", lambda self: _no_offscreen())
    original_close = BipedEnv.close
    monkeypatch.setattr(BipedEnv, "close", lambda self: (closed.append(True), original_close(self)))
    with pytest.raises(SystemExit) as info:
        main(["snapshot", "--env", "biped_envs/AnklePrototype-v0", "--out", str(tmp_path / "s.png")])
    assert str(info.value) == f"error: {NO_GL}"
    assert closed and not (tmp_path / "s.png").exists()


def _renders_offscreen() -> bool:
    from biped_envs import gl
    return gl.offscreen_problem() is None


@pytest.mark.skipif(not _renders_offscreen(), reason="no offscreen OpenGL platform here")
def test_eval_video_at_the_given_rate_and_size(tmp_path, capsys):
    imageio = pytest.importorskip("imageio.v2")
    pytest.importorskip("imageio_ffmpeg")
    import math

    video, js = tmp_path / "v.mp4", tmp_path / "r.json"
    assert main(["eval", "--env", "biped_envs/AnklePrototype-v0", "--episodes", "1", "--quiet", "--env-kwargs",
                 "episode_seconds=0.5", "--video", str(video), "--video-fps", "10", "--video-size", "160x120",
                 "--json", str(js)]) == 0
    result = json.loads(js.read_text())
    seconds = result["per_episode"][0]["length"] * 0.01  # the ankle prototype's 100 Hz control
    assert result["video_fps"] == 10.0
    assert result["video_frames"] == math.floor(seconds * 10 + 1e-6) + 1
    reader = imageio.get_reader(str(video), format="FFMPEG")
    frames = [frame for frame in reader]  # (list() asks the reader its length: inf)
    reader.close()
    assert len(frames) == result["video_frames"] and frames[0].shape == (120, 160, 3)
    assert f"({result['video_frames']} frames at 10 fps)" in capsys.readouterr().out


# --------------------------------------------------------------------------------------------- compare, walking
def test_compare_shows_the_walking_distance_and_steps(tmp_path, capsys):
    js, md = tmp_path / "c.json", tmp_path / "c.md"
    assert main(["compare", "--env", "biped_envs/HOAP3Walk-v0", "--policies", "zmp-preview,zero", "--episodes", "1",
                 "--env-kwargs", "steps=2", "--json", str(js), "--markdown", str(md), "--quiet"]) == 0
    rows = {r["policy"]: r["metrics"] for r in json.loads(js.read_text())["rows"]}
    walked, fell = rows["zmp-preview"], rows["zero"]
    assert walked["distance_m"] > 0.1 and walked["steps_completed"] >= 2 and walked["steps_completed_min"] >= 2
    assert fell["fell"] and fell["distance_m"] < walked["distance_m"]
    table = md.read_text()
    head = next(line for line in table.splitlines() if line.startswith("| policy"))
    assert "| distance (m) | steps (mean / min) |" in head
    cells = next(line for line in table.splitlines() if line.startswith("| `zmp-preview`")).split(" | ")
    column = head.split(" | ").index("distance (m)")
    assert cells[column] == f"{walked['distance_m']:.3f}"
    assert cells[column + 1] == f"{walked['steps_completed']:.1f} / {walked['steps_completed_min']}"
    assert table in capsys.readouterr().out


def test_compare_of_a_balance_env_has_no_walking_columns(tmp_path):
    from agents.experiments.compare import markdown_table

    metrics = {"return_mean": 1.0, "return_std": 0.0, "fall_rate": 0.0, "fall_rate_ci95": [0.0, 0.8],
               "zmp_margin_min_mm": 5.0, "zmp_margin_p5_mm": 6.0}
    table = markdown_table({"env": "E", "seed": 0, "episodes": 1, "rows": [{"policy": "p", "metrics": metrics}]})
    assert "distance" not in table and "steps" not in table


@pytest.mark.skipif(not _renders_offscreen(), reason="no offscreen OpenGL platform here")
def test_a_policy_that_cannot_be_built_leaves_no_recorder_open(tmp_path, monkeypatch):
    from agents.evaluate import evaluate
    from biped_envs.video import VideoRecorder

    closed = []
    original = VideoRecorder.close
    monkeypatch.setattr(VideoRecorder, "close", lambda self: (closed.append(True), original(self)))

    def bad_policy(env):
        raise ValueError("model spaces differ")

    with pytest.raises(ValueError, match="model spaces differ"):
        evaluate("biped_envs/AnklePrototype-v0", bad_policy, 1, video=tmp_path / "v.mp4", progress=False)
    assert closed
