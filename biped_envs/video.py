"""MP4 videos of an episode at a fixed video rate, drawn with the fast renderer settings.

:class:`VideoRecorder` renders one row of an env (a :class:`~biped_envs.env.BipedEnv` or a
:class:`~biped_envs.vector.BipedVectorEnv`, wrapped or not) into an MP4 while it steps. It keeps video
time equal to simulation time: after the control step ending at time t the video holds
``floor(t * fps) + 1`` frames (frame k shows the first control step at or after k / fps), so a frame is
rendered only when the simulation passes the next frame time (a 100 Hz task at 30 fps renders every
third or fourth step); a video rate above the control rate repeats frames instead of speeding up.

Frames come from the recorder's own offscreen renderer of the row's state (the env needs no
``render_mode``), drawn with :data:`~biped_envs.rendering.FAST_QUALITY` by default: no shadows, reflections
or multisampling, the costs of software OpenGL (EGL or OSMesa on CPUs). The overlay (ZMP, support
polygon, CoM, push arrows) is on by default.

Usage::

    env = gym.make("biped_envs/TEOWalk-v0")
    obs, _ = env.reset(seed=0)
    with VideoRecorder("walk.mp4", env) as video:
        video.maybe_capture(env)                      # the reset frame
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            video.maybe_capture(env)                  # renders only when a frame is due
            done = terminated or truncated

or :func:`record_episode`. MP4s are H.264 through imageio-ffmpeg (the ``dev`` extra).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .rendering import FAST_QUALITY, FrameRenderer, RenderSettings, check_frame_size, resolve_camera

DEFAULT_FPS = 30.0
DEFAULT_SIZE = (640, 480)
#: slack on frame times (s * fps): control times are multiples of dt up to rounding
_FRAME_EPS = 1e-6


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` -> (640, 480) (width, height; positive integers).

    Raises:
        ValueError: for anything else.
    """
    try:
        width, height = (int(v) for v in str(text).lower().split("x"))
    except ValueError:
        raise ValueError(f"video size {text!r} must be WIDTHxHEIGHT, e.g. 640x480") from None
    if width < 1 or height < 1:
        raise ValueError(f"video size {text!r} must be positive")
    return width, height


class Mp4Writer:
    """Frames appended one by one to an MP4 (H.264 through imageio-ffmpeg), never held in memory."""

    def __init__(self, path: str | Path, fps: float):
        path = self.check_path(path)
        try:
            import imageio.v2 as imageio
            import imageio_ffmpeg  # noqa: F401  (the writer's ffmpeg binary)
        except ImportError as exc:
            raise RuntimeError("videos need imageio and imageio-ffmpeg: pip install 'biped-envs[dev]'") from exc
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path, self.frames = path, 0
        self._writer = imageio.get_writer(str(path), format="FFMPEG", fps=fps, codec="libx264", quality=7,
                                          macro_block_size=8, ffmpeg_log_level="error",
                                          ffmpeg_params=["-preset", "veryfast"])

    @staticmethod
    def check_path(path: str | Path) -> Path:
        """``path`` as a Path; raise ValueError unless it ends in ``.mp4``."""
        path = Path(path)
        if path.suffix.lower() != ".mp4":
            raise ValueError(f"video path {str(path)!r} must end in .mp4")
        return path

    def add(self, frame: np.ndarray) -> None:
        """Append one (height, width, 3) uint8 frame."""
        self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the file (idempotent)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None


class VideoRecorder:
    """One env row's episode as an MP4 at ``fps`` frames per second of simulation time.

    Args:
        path: the ``.mp4`` file (its folder is created).
        env: the env whose task is drawn (single or vector, wrapped or not: ``env.unwrapped`` has
            ``task`` and ``core``).
        fps: video rate (default 30); frames are rendered only as simulation time passes frame times.
        size: (width, height) in pixels (default 640 x 480), at most the model's offscreen buffer.
        camera: camera name or id (None: the model's default, ``track``; -1 the free camera).
        overlay: draw the ZMP, support polygon, CoM and push arrows (default True).
        settings: renderer settings (default :data:`~biped_envs.rendering.FAST_QUALITY`).

    Raises:
        ValueError / TypeError: a bad path, rate, size or camera; RuntimeError: no offscreen OpenGL
            platform (one line saying what to set or install) or no imageio-ffmpeg.
    """

    def __init__(self, path: str | Path, env: Any, *, fps: float = DEFAULT_FPS,
                 size: tuple[int, int] = DEFAULT_SIZE, camera: str | int | None = None, overlay: bool = True,
                 settings: RenderSettings = FAST_QUALITY):
        if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
            raise ValueError(f"fps={fps!r} must be a positive number of frames per second")
        Mp4Writer.check_path(path)
        task = env.unwrapped.task
        width, height = size
        check_frame_size(task.model, width, height)
        self.fps = float(fps)
        self._renderer = FrameRenderer(task, width, height, resolve_camera(task.model, camera), bool(overlay),
                                       settings)
        try:
            self._writer = Mp4Writer(path, self.fps)
        except Exception:
            self._renderer.close()
            raise
        self.path = self._writer.path
        self.rendered = 0   # frames rendered (the rest of ``frames`` are repeats)

    @property
    def frames(self) -> int:
        """Frames written so far."""
        return self._writer.frames

    def due(self, t: float) -> int:
        """How many frames the video lacks once it covers simulation time ``t`` (s)."""
        return math.floor(t * self.fps + _FRAME_EPS) + 1 - self.frames

    def capture(self, t: float, state: np.ndarray, sensordata: np.ndarray, xfrc: np.ndarray | None = None) -> int:
        """Bring the video up to time ``t`` with the frame of this state (full physics ``state``, one row of
        ``sensordata``, the applied wrenches ``xfrc`` for the push arrows); return the frames appended
        (0 where no frame is due: nothing is rendered)."""
        n = self.due(t)
        if n <= 0:
            return 0
        frame = self._renderer.frame(state, sensordata, xfrc)
        self.rendered += 1
        for _ in range(n):
            self._writer.add(frame)
        return n

    def maybe_capture(self, env: Any, row: int = 0, t: float | None = None) -> int:
        """:meth:`capture` of ``env``'s row ``row`` at its control time (``t`` None: ``core.time()[row]``,
        steps since its reset times dt); call after the reset and after every step."""
        core = env.unwrapped.core
        if t is None:
            t = float(core.time()[row])
        if self.due(t) <= 0:
            return 0
        sim = core.sim
        return self.capture(t, sim.state[row], sim.sensordata[row], sim.xfrc[row])

    def close(self) -> None:
        """Finish the MP4 and free the GL context (idempotent)."""
        self._writer.close()
        self._renderer.close()

    def __enter__(self) -> "VideoRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def record_episode(env: Any, act: Callable[[np.ndarray], np.ndarray], path: str | Path, *, seed: int | None = None,
                   max_steps: int | None = None, **recorder_kwargs: Any) -> dict[str, Any]:
    """Play one episode of the single env ``env`` with ``act(obs) -> action`` (up to ``max_steps`` steps)
    and record it (:class:`VideoRecorder` kwargs: ``fps``, ``size``, ``camera``, ``overlay``,
    ``settings``); return ``{"path", "frames", "rendered", "steps", "seconds"}``."""
    obs, _ = env.reset(seed=seed)
    steps = 0
    with VideoRecorder(path, env, **recorder_kwargs) as video:
        video.maybe_capture(env)
        done = False
        while not done and (max_steps is None or steps < max_steps):
            obs, _, terminated, truncated, _ = env.step(act(obs))
            steps += 1
            video.maybe_capture(env)
            done = terminated or truncated
    return {"path": str(video.path), "frames": video.frames, "rendered": video.rendered, "steps": steps,
            "seconds": steps * env.unwrapped.task.dt}
