"""The OpenGL platform choice (biped_envs.gl): headless Linux without MUJOCO_GL gets EGL (else OSMesa) before
mujoco is imported, a user's setting is kept, and where nothing can render the error is one line."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from biped_envs import gl

HEADLESS_LINUX = sys.platform.startswith("linux") and not gl.has_display()
needs_headless_linux = pytest.mark.skipif(not HEADLESS_LINUX, reason="the automatic choice applies to headless Linux")


def _environ(**changes: str | None) -> dict[str, str]:
    """os.environ without any GL/display setting, with ``changes`` applied (None removes)."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    for key, value in changes.items():
        if value is not None:
            env[key] = value
    return env


def _python(script: str, **changes: str | None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(script)], env=_environ(**changes),
                          capture_output=True, text=True, timeout=180)


# ------------------------------------------------------------------------------------------- choice
@pytest.mark.parametrize("environ, loads, expected", [
    ({}, {"egl", "osmesa"}, "egl"),
    ({}, {"osmesa"}, "osmesa"),
    ({}, set(), None),
    ({"MUJOCO_GL": "glfw"}, {"egl"}, None),                 # the user's choice stands
    ({"MUJOCO_GL": ""}, {"egl"}, None),                     # even an empty one
    ({"DISPLAY": ":0"}, {"egl"}, None),                     # GLFW works with a display
    ({"WAYLAND_DISPLAY": "wayland-0"}, {"egl"}, None),
    ({"PYOPENGL_PLATFORM": "osmesa"}, {"egl", "osmesa"}, "osmesa"),   # PyOpenGL's platform decides
    ({"PYOPENGL_PLATFORM": "egl"}, {"osmesa"}, None),
    ({"PYOPENGL_PLATFORM": "glx"}, {"egl", "osmesa"}, None),
])
def test_choice_on_headless_linux(environ, loads, expected):
    assert gl.choose(environ, "linux", loads=lambda p: p in loads) == expected


@pytest.mark.parametrize("platform", ["darwin", "win32"])
def test_no_choice_off_linux(platform):
    assert gl.choose({}, platform, loads=lambda p: True) is None


@pytest.mark.parametrize("seen, loadable, needle", [
    ("osmesa", {"egl"}, "MUJOCO_GL=osmesa but libOSMesa cannot be loaded"),
    ("egl", set(), "apt-get install libegl1"),
    ("off", {"egl"}, "disabled"),
])
def test_problems_are_one_line_with_what_to_do(monkeypatch, seen, loadable, needle):
    monkeypatch.setitem(gl.STATE, "seen", seen)
    monkeypatch.setitem(gl.STATE, "configured", True)
    monkeypatch.setattr(gl, "load_error", lambda p: None if p in loadable else f"lib{p}.so: cannot open")
    problem = gl.offscreen_problem()
    assert problem is not None and "\n" not in problem and needle in problem
    assert "MUJOCO_GL=" in problem
    if loadable:
        assert f"MUJOCO_GL={sorted(loadable)[0]}" in problem  # the platform that works here is named


def test_a_loadable_platform_has_no_problem(monkeypatch):
    monkeypatch.setitem(gl.STATE, "seen", "egl")
    monkeypatch.setitem(gl.STATE, "configured", True)
    monkeypatch.setattr(gl, "load_error", lambda p: None)
    assert gl.offscreen_problem() is None


def test_context_error_is_one_line():
    exc = gl.context_error(ImportError("first line\nsecond line\nthird"))
    assert isinstance(exc, RuntimeError) and "\n" not in str(exc) and "first line" in str(exc)


# -------------------------------------------------------------------------------------- subprocesses
@needs_headless_linux
def test_unset_mujoco_gl_renders_headless():
    if not (gl.library_loads("egl") or gl.library_loads("osmesa")):
        pytest.skip("neither libEGL nor libOSMesa loads here")
    run = _python("""
        import os, biped_envs, gymnasium as gym
        env = gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array", width=64, height=48)
        env.reset(seed=0)
        frame = env.render()
        print(os.environ["MUJOCO_GL"], os.environ["PYOPENGL_PLATFORM"], frame.shape, float(frame.std()))
        print(env.unwrapped.metadata["render_modes"])
    """)
    assert run.returncode == 0, run.stderr
    first, modes = run.stdout.strip().splitlines()[-2:]
    chosen, pyopengl, *_, std = first.split()
    assert chosen == ("egl" if gl.library_loads("egl") else "osmesa") and pyopengl == chosen
    assert float(std) > 0 and modes == "['rgb_array']"
    assert "GLFWError" not in run.stderr


def _unusable_platforms() -> list:
    params = [pytest.param("glx", id="glx-without-display")]
    params.append(pytest.param("osmesa", marks=pytest.mark.skipif(gl.library_loads("osmesa"),
                                                                  reason="libOSMesa loads here")))
    return params


@needs_headless_linux
@pytest.mark.parametrize("platform", _unusable_platforms())
def test_an_unusable_platform_is_a_one_line_error(platform):
    run = _python("""
        import biped_envs, gymnasium as gym
        assert "rgb_array" not in gym.make("biped_envs/AnklePrototype-v0").unwrapped.metadata["render_modes"]
        try:
            gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array")
        except RuntimeError as exc:
            print("ERROR", exc)
    """, MUJOCO_GL=platform)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ERROR "), run.stdout
    assert f"MUJOCO_GL={platform}" in lines[0]
    if gl.library_loads("egl"):
        assert "set MUJOCO_GL=egl" in lines[0]


@needs_headless_linux
def test_mujoco_imported_first_is_named_in_the_error():
    run = _python("""
        import mujoco, biped_envs, gymnasium as gym
        try:
            gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array")
        except RuntimeError as exc:
            print("ERROR", exc)
    """)
    assert run.returncode == 0, run.stderr
    assert "imported before biped_envs" in run.stdout and "Traceback" not in run.stderr


@needs_headless_linux
def test_eval_video_on_an_unusable_platform_prints_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-c", "import sys; from agents.cli import main; sys.exit(main())",
                          "eval", "--env", "biped_envs/AnklePrototype-v0", "--episodes", "1", "--quiet",
                          "--env-kwargs", "episode_seconds=0.1", "--video", str(tmp_path / "v.mp4")],
                         env=_environ(MUJOCO_GL="glx"), capture_output=True, text=True, timeout=180)
    assert run.returncode == 1
    err = run.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: offscreen rendering failed"), run.stderr


@needs_headless_linux
def test_snapshot_on_an_unusable_platform_prints_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-c", "import sys; from agents.cli import main; sys.exit(main())",
                          "snapshot", "--env", "biped_envs/AnklePrototype-v0", "--out", str(tmp_path / "s.png")],
                         env=_environ(MUJOCO_GL="glx"), capture_output=True, text=True, timeout=180)
    assert run.returncode == 1
    err = run.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: offscreen rendering failed"), run.stderr
