"""Score any Policy on any env id: the same seeds, episodes and metrics for every policy.

Episode i is played from ``reset(seed=seed + i)``. Episodes run in waves of ``num_envs`` on
the native vector env; since row i of a vector env seeded with s + i is bit-identical to the
single env seeded with s + i, results do not depend on ``num_envs``.

Metrics (means over episodes unless said otherwise): ``return_mean``, ``return_std``,
``episode_length_mean``, ``fall_rate`` (terminated, physics errors included) with a 95 %
Wilson interval, ``physics_error_rate``, ``tracking_rms_deg`` / ``tracking_max_deg`` (all
joints, when the task reports ``tracking_error``), ``zmp_margin_min_mm`` (minimum over
episodes of the per-episode minimum signed ZMP margin) and ``zmp_margin_p5_mm``, and the same two
for the capture point's margin (``capture_margin_min_mm`` / ``_p5_mm``) where the task reports
``capture_point_margin``. Walking envs (whose info
has ``distance_m``) add ``distance_m`` and ``steps_completed`` (means of the per-episode final values),
``steps_completed_min`` and ``fell`` (whether any episode fell).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from biped_envs.video import DEFAULT_FPS, DEFAULT_SIZE, VideoRecorder

from .policy import Policy
from .provenance import versions


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion k/n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class Trace:
    """Time series of one episode (for plots and reports)."""

    t: list = field(default_factory=list)
    obs: list = field(default_factory=list)
    zmp: list = field(default_factory=list)
    margin: list = field(default_factory=list)
    tracking_error: list = field(default_factory=list)
    action: list = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v) for k, v in self.__dict__.items()}


def evaluate(env_id: str, policy_factory, episodes: int, seed: int = 0, num_envs: int = 1,
             env_kwargs: dict | None = None, progress: bool = True, trace_episodes: int = 1,
             video: str | Path | None = None, video_camera: str | int | None = None,
             video_overlay: bool = True, video_fps: float = DEFAULT_FPS,
             video_size: tuple[int, int] = DEFAULT_SIZE) -> dict[str, Any]:
    """Run ``episodes`` episodes; return the JSON-able result and the traces of the first episodes.

    ``policy_factory(env) -> Policy`` builds the policy for the (vector) env. With ``video`` (an .mp4
    path) the first episode (seed ``seed``, row 0 of the first wave) is recorded headless by a
    :class:`~biped_envs.video.VideoRecorder` (its own renderer; the env renders nothing) from camera
    ``video_camera`` (the model's default if None), ZMP / support-polygon overlay on unless
    ``video_overlay`` is False, ``video_size`` (width, height) pixels at ``video_fps`` frames per second of
    simulation time (a frame is rendered only when one is due); the result then holds ``video`` (path),
    ``video_frames`` and ``video_fps``.
    """
    from tqdm import tqdm

    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    if num_envs < 1:
        raise ValueError(f"num_envs={num_envs} must be >= 1")
    env_kwargs = dict(env_kwargs or {})
    venv = gym.make_vec(env_id, num_envs=min(num_envs, episodes), **env_kwargs)
    writer = None
    try:
        writer = VideoRecorder(video, venv, fps=video_fps, size=video_size, camera=video_camera,
                               overlay=bool(video_overlay)) if video is not None else None
        policy: Policy = policy_factory(venv)
    except (RuntimeError, TypeError, ValueError):  # what the CLI reports as one line: nothing left open
        if writer is not None:
            writer.close()
        venv.close()
        raise
    n = venv.num_envs
    dt = venv.unwrapped.task.dt
    stride_seconds = getattr(venv.unwrapped.task, "stride_seconds", None)
    stride = None if stride_seconds is None else int(round(stride_seconds / dt))
    per_episode: list[dict[str, Any]] = []
    traces: list[Trace] = []
    bar = tqdm(total=episodes, desc=f"eval {env_id}", unit="ep", disable=not progress, file=sys.stderr)
    interrupted = False
    try:
        for start in range(0, episodes, n):
            seeds = [seed + start + i for i in range(n)]
            count = min(n, episodes - start)
            obs, _ = venv.reset(seed=seeds)
            recording = writer is not None and start == 0
            if recording:
                writer.maybe_capture(venv)
            state, starts = None, np.ones(n, dtype=bool)
            live = np.zeros(n, dtype=bool)
            live[:count] = True
            acc = [_EpisodeAccumulator(seeds[i], stride) for i in range(n)]
            wave_traces = [Trace() for _ in range(min(count, max(0, trace_episodes - start)))]
            steps = 0
            while live.any():
                action, state = policy.predict(obs, state, starts, deterministic=True)
                new_obs, reward, terminated, truncated, info = venv.step(action)
                steps += 1
                if recording and live[0]:
                    writer.maybe_capture(venv)
                for i in np.flatnonzero(live):
                    acc[i].add(reward[i], info, i)
                    if i < len(wave_traces):
                        tr = wave_traces[i]
                        tr.t.append(steps * dt)
                        tr.obs.append(new_obs[i].copy())
                        tr.zmp.append(info["zmp"][i].copy())
                        tr.margin.append(float(info["zmp_margin"][i]))
                        tr.action.append(np.asarray(action[i], dtype=float).copy())
                        if "tracking_error" in info:
                            tr.tracking_error.append(info["tracking_error"][i].copy())
                done = terminated | truncated
                for i in np.flatnonzero(live & done):
                    per_episode.append(acc[i].finish(bool(terminated[i]), steps))
                    live[i] = False
                    bar.update(1)
                starts = done
                obs = new_obs
            traces.extend(wave_traces)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        if writer is not None:
            writer.close()
        venv.close()
    per_episode.sort(key=lambda e: e["seed"])
    result = {"env": env_id, "env_kwargs": env_kwargs, "seed": seed, "episodes": len(per_episode),
              "metrics": summarize(per_episode), "per_episode": per_episode, "versions": versions()}
    if writer is not None:
        result["video"], result["video_frames"], result["video_fps"] = str(writer.path), writer.frames, writer.fps
    if interrupted:
        result["interrupted"] = True
    return {"result": result, "traces": traces}


def velocity_tracking_errors(command: np.ndarray, velocity: np.ndarray, yaw_rate: np.ndarray,
                             stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-stride errors of an episode on velocity commands: ``(|mean v_xy - c_xy| (W,), |mean w_z - c_wz| (W,))``
    over the windows of ``stride`` samples (one stride: two steps) that lie inside one command's hold, leaving out
    the first stride after each command change (the walk's start and the re-planned steps). ``command`` (n, 3),
    ``velocity`` (n, 2; the CoM's, heading frame), ``yaw_rate`` (n,)."""
    n = command.shape[0]
    lin, ang = [], []
    change = np.flatnonzero(np.any(np.diff(command, axis=0) != 0.0, axis=1)) + 1
    for a, b in zip(np.concatenate([[0], change]), np.concatenate([change, [n]])):
        for w in range(a + stride, b - stride + 1, stride):
            c = command[w]
            lin.append(float(np.linalg.norm(velocity[w:w + stride].mean(axis=0) - c[:2])))
            ang.append(abs(float(yaw_rate[w:w + stride].mean()) - float(c[2])))
    return np.array(lin), np.array(ang)


class _EpisodeAccumulator:
    def __init__(self, seed: int, stride: int | None = None):
        self.seed = seed
        self.ret = 0.0
        self.length = 0
        self.sq = 0.0
        self.count = 0
        self.max_err = 0.0
        self.margins: list[float] = []
        self.capture_margins: list[float] = []
        self.physics_error = False
        self.has_tracking = False
        self.walk: dict[str, float] | None = None
        self.stride = stride
        self.commands: list[np.ndarray] = []
        self.velocity: list[np.ndarray] = []
        self.yaw_rate: list[float] = []

    def add(self, reward: float, info: dict, i: int) -> None:
        self.ret += float(reward)
        self.length += 1
        self.margins.append(float(info["zmp_margin"][i]))
        self.physics_error |= bool(info["physics_error"][i])
        if "capture_point_margin" in info:
            self.capture_margins.append(float(info["capture_point_margin"][i]))
        if "distance_m" in info:
            self.walk = {"distance_m": float(info["distance_m"][i]),
                         "steps_completed": int(info["steps_completed"][i])}
        if "command" in info:
            self.commands.append(np.asarray(info["command"][i], dtype=float).copy())
            self.velocity.append(np.asarray(info["com_velocity"][i], dtype=float).copy())
            self.yaw_rate.append(float(info["yaw_rate"][i]))
        if "tracking_error" in info:
            e = np.degrees(np.asarray(info["tracking_error"][i], dtype=float))
            self.has_tracking = True
            self.sq += float(np.sum(e * e))
            self.count += e.size
            self.max_err = max(self.max_err, float(np.max(np.abs(e))))

    def finish(self, terminated: bool, steps: int) -> dict[str, Any]:
        m = np.asarray(self.margins)
        out = {"seed": self.seed, "return": self.ret, "length": self.length, "fell": terminated,
               "physics_error": self.physics_error,
               "zmp_margin_min_mm": 1000.0 * float(m.min()), "zmp_margin_p5_mm": 1000.0 * float(np.percentile(m, 5))}
        if self.capture_margins:
            c = np.asarray(self.capture_margins)
            out["capture_margin_min_mm"] = 1000.0 * float(c.min())
            out["capture_margin_p5_mm"] = 1000.0 * float(np.percentile(c, 5))
        if self.walk is not None:
            out.update(self.walk)
        if self.has_tracking:
            out["tracking_rms_deg"] = math.sqrt(self.sq / max(1, self.count))
            out["tracking_max_deg"] = self.max_err
        if self.commands and self.stride:
            lin, ang = velocity_tracking_errors(np.array(self.commands), np.array(self.velocity),
                                                np.array(self.yaw_rate), self.stride)
            out["velocity_windows"] = int(lin.size)
            out["velocity_error_sq"] = float(np.sum(lin ** 2))
            out["yaw_rate_error_sq"] = float(np.sum(ang ** 2))
        return out


def summarize(per_episode: list[dict[str, Any]]) -> dict[str, Any]:
    if not per_episode:
        return {}
    returns = np.array([e["return"] for e in per_episode])
    falls = sum(e["fell"] for e in per_episode)
    n = len(per_episode)
    metrics: dict[str, Any] = {
        "return_mean": float(returns.mean()), "return_std": float(returns.std()),
        "episode_length_mean": float(np.mean([e["length"] for e in per_episode])),
        "fall_rate": falls / n, "fall_rate_ci95": list(wilson_interval(falls, n)),
        "physics_error_rate": sum(e["physics_error"] for e in per_episode) / n,
        "zmp_margin_min_mm": float(min(e["zmp_margin_min_mm"] for e in per_episode)),
        "zmp_margin_p5_mm": float(np.mean([e["zmp_margin_p5_mm"] for e in per_episode])),
    }
    if "capture_margin_min_mm" in per_episode[0]:
        metrics["capture_margin_min_mm"] = float(min(e["capture_margin_min_mm"] for e in per_episode))
        metrics["capture_margin_p5_mm"] = float(np.mean([e["capture_margin_p5_mm"] for e in per_episode]))
    if "distance_m" in per_episode[0]:
        metrics["distance_m"] = float(np.mean([e["distance_m"] for e in per_episode]))
        metrics["steps_completed"] = float(np.mean([e["steps_completed"] for e in per_episode]))
        metrics["steps_completed_min"] = int(min(e["steps_completed"] for e in per_episode))
        metrics["fell"] = bool(falls > 0)
    if "velocity_windows" in per_episode[0]:
        windows = sum(e["velocity_windows"] for e in per_episode)
        metrics["velocity_windows"] = windows
        metrics["velocity_error_rms_mps"] = (math.sqrt(sum(e["velocity_error_sq"] for e in per_episode) / windows)
                                             if windows else math.nan)
        metrics["yaw_rate_error_rms_radps"] = (math.sqrt(sum(e["yaw_rate_error_sq"] for e in per_episode) / windows)
                                               if windows else math.nan)
    if "tracking_rms_deg" in per_episode[0]:
        metrics["tracking_rms_deg"] = float(np.mean([e["tracking_rms_deg"] for e in per_episode]))
        metrics["tracking_max_deg"] = float(max(e["tracking_max_deg"] for e in per_episode))
    return metrics


def format_metrics(result: dict[str, Any]) -> str:
    lines = [f"env {result['env']}  policy {result.get('policy', '?')}  seed {result['seed']}  "
             f"episodes {result['episodes']}", f"{'metric':<24}{'value':>14}"]
    for key, value in result["metrics"].items():
        if isinstance(value, bool):
            text = str(value)
        elif isinstance(value, list):
            text = "[" + ", ".join(f"{v:.3f}" for v in value) + "]"
        else:
            text = f"{value:.4g}"
        lines.append(f"{key:<24}{text:>14}")
    return "\n".join(lines)
