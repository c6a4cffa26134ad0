"""Videos (biped_envs.video): frames only at the video rate with video time = simulation time, the fast
renderer settings, readable MP4s, and Gymnasium's RecordVideo wrapper on these envs."""

from __future__ import annotations

import math
import time

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from biped_envs import gl, rendering
from biped_envs.video import DEFAULT_FPS, DEFAULT_SIZE, Mp4Writer, VideoRecorder, parse_size, record_episode

needs_gl = pytest.mark.skipif(gl.offscreen_problem() is not None, reason=str(gl.offscreen_problem()))
ANKLE = "biped_envs/AnklePrototype-v0"   # dt 0.01 s
TEO = "biped_envs/TEOBalance-v0"         # dt 0.02 s


def _read(path) -> tuple[list[np.ndarray], float]:
    imageio = pytest.importorskip("imageio.v2")
    reader = imageio.get_reader(str(path), format="FFMPEG")
    fps = reader.get_meta_data()["fps"]
    frames = [f for f in reader]
    reader.close()
    return frames, fps


def test_parse_size():
    assert parse_size("640x480") == (640, 480) and parse_size("320X240") == (320, 240)
    for bad in ("640", "640x", "axb", "0x480", "640x480x3"):
        with pytest.raises(ValueError, match="WIDTHxHEIGHT|positive"):
            parse_size(bad)


def test_defaults():
    assert DEFAULT_FPS == 30 and DEFAULT_SIZE == (640, 480)


def test_mp4_path_must_end_in_mp4(tmp_path):
    with pytest.raises(ValueError, match=r"\.mp4"):
        Mp4Writer(tmp_path / "x.gif", 30)


@needs_gl
@pytest.mark.parametrize("kwargs, error", [({"fps": 0}, ValueError), ({"fps": float("nan")}, ValueError),
                                           ({"size": (5000, 480)}, ValueError), ({"camera": "top"}, ValueError),
                                           ({"size": (64.0, 48)}, TypeError)])
def test_bad_recorder_args(tmp_path, kwargs, error):
    env = gym.make(ANKLE)
    with pytest.raises(error):
        VideoRecorder(tmp_path / "v.mp4", env, **kwargs)
    assert not (tmp_path / "v.mp4").exists()
    env.close()


@needs_gl
def test_frames_only_at_the_video_rate(tmp_path):
    """A 100 Hz task at 30 fps: floor(t * 30) + 1 frames after time t, each rendered once, in a readable MP4."""
    env = gym.make(ANKLE, episode_seconds=0.5)
    result = record_episode(env, lambda obs: env.action_space.sample(), tmp_path / "ankle.mp4", seed=0,
                            size=(160, 120))
    env.close()
    assert result["steps"] == 50 and result["seconds"] == pytest.approx(0.5)
    assert result["frames"] == math.floor(0.5 * 30 + 1e-6) + 1 == 16
    assert result["rendered"] == result["frames"]
    frames, fps = _read(result["path"])
    assert fps == pytest.approx(30) and len(frames) == 16 and frames[0].shape == (120, 160, 3)
    assert np.abs(frames[-1].astype(int) - frames[0]).mean() > 0.1  # the pendulum moved


@needs_gl
def test_a_rate_above_the_control_rate_repeats_frames(tmp_path):
    """A 50 Hz task at 60 fps: the video keeps real time by repeating frames, rendering each state once."""
    env = gym.make(TEO)
    env.reset(seed=0)
    with VideoRecorder(tmp_path / "teo.mp4", env, fps=60, size=(64, 48), overlay=False) as video:
        assert video.maybe_capture(env) == 1
        for _ in range(10):
            env.step(env.unwrapped.task.nominal_action)
            video.maybe_capture(env)
        assert video.frames == math.floor(10 * 0.02 * 60 + 1e-6) + 1 == 13 and video.rendered == 11
    env.close()
    assert len(_read(tmp_path / "teo.mp4")[0]) == 13


@needs_gl
def test_default_recorder_is_fast_quality(tmp_path):
    env = gym.make(TEO)
    env.reset(seed=0)
    model = env.unwrapped.task.model
    q = model.vis.quality
    before = (q.offsamples, q.shadowsize, q.numslices, q.numstacks)
    video = VideoRecorder(tmp_path / "teo.mp4", env)
    flags = video._renderer._renderer.scene.flags
    assert not flags[mujoco.mjtRndFlag.mjRND_SHADOW] and not flags[mujoco.mjtRndFlag.mjRND_REFLECTION]
    assert flags[mujoco.mjtRndFlag.mjRND_SKYBOX]  # cheap, kept
    assert (q.offsamples, q.shadowsize, q.numslices, q.numstacks) == before  # the model is left as it was
    video.maybe_capture(env)
    video.close()
    frames, _ = _read(tmp_path / "teo.mp4")
    assert frames[0].shape == (480, 640, 3)
    env.close()


@pytest.mark.slow
@needs_gl
def test_fast_quality_costs_a_fraction_of_full_quality():
    """CPU time per 640x480 frame of TEO: the fast settings take well under half the full ones (about a tenth
    on software OpenGL; on a GPU both are cheap, and the test only asks fast <= full)."""
    env = gym.make(TEO)
    env.reset(seed=0)
    task, sim = env.unwrapped.task, env.unwrapped.core.sim
    cost = {}
    for name, settings in (("fast", rendering.FAST_QUALITY), ("full", rendering.FULL_QUALITY)):
        renderer = rendering.FrameRenderer(task, 640, 480, 0, True, settings)
        renderer.frame(sim.state[0], sim.sensordata[0])
        start = time.process_time()
        for _ in range(5):
            renderer.frame(sim.state[0], sim.sensordata[0])
        cost[name] = (time.process_time() - start) / 5
        renderer.close()
    env.close()
    assert cost["fast"] <= cost["full"]
    if cost["full"] > 0.05:  # software rendering
        assert cost["fast"] < 0.5 * cost["full"], cost


@needs_gl
def test_gymnasium_record_video_wrapper(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make(ANKLE, render_mode="rgb_array", width=64, height=48, episode_seconds=0.1)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda episode: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    frames, fps = _read(videos[0])
    # at the env's render_fps (its control rate); 11 frames captured (the reset and 10 steps), of which moviepy's
    # MP4 reads back 10 here (moviepy 2.2, imageio-ffmpeg 0.8)
    assert fps == pytest.approx(100) and len(frames) in (10, 11) and frames[0].shape == (48, 64, 3)
