"""Rendering: frames show the robot, every camera renders, the overlay draws (pushes included), the metadata
lists the render modes that work, the vector env renders the chosen row, ``biped eval --video`` writes a
readable MP4, the human viewer opens under Xvfb, and the visual geoms leave the physics bit-identical."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from biped_envs import gl, rendering
from biped_envs.robots import ankle, dip, teo

MODEL_IDS = ["biped_envs/AnklePrototype-v0", "biped_envs/DoublePendulum-v0", "biped_envs/TEOBalance-v0"]
# each model's render test costs several seconds (a GL context, a model): TEO in the default tier, the rest slow
TEO_FIRST = [pytest.param(e, marks=() if "TEO" in e else pytest.mark.slow) for e in MODEL_IDS]
ANKLE_FIRST = [pytest.param(e, marks=() if "Ankle" in e else pytest.mark.slow) for e in MODEL_IDS]
CAMERAS = ("track", "side", "front")
W, H = 160, 120


def _gl_available() -> bool:
    try:
        r = mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 8, 8)
        r.close()
        return True
    except Exception:  # no GL context of any kind (EGL, OSMesa, GLFW)
        return False


needs_gl = pytest.mark.skipif(not _gl_available(), reason="no OpenGL context (set MUJOCO_GL=egl or osmesa)")


def robot_masks(env: gym.Env, cameras) -> list[np.ndarray]:
    """Per camera, (H, W) bool: pixels showing a geom of a robot body (body id > 0), by MuJoCo's
    segmentation render of the env's current state."""
    base = env.unwrapped
    model = base.task.model
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, base.core.sim.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(model, data)
    r = mujoco.Renderer(model, H, W)
    r.enable_segmentation_rendering()
    masks = []
    for camera in cameras:
        r.update_scene(data, camera=camera)
        seg = r.render()
        objid, objtype = seg[..., 0], seg[..., 1]
        geom = (objtype == int(mujoco.mjtObj.mjOBJ_GEOM)) & (objid >= 0)
        body = np.where(geom, model.geom_bodyid[np.clip(objid, 0, model.ngeom - 1)], 0)
        masks.append(body > 0)
    r.close()
    return masks


def robot_mask(env: gym.Env, camera: str | int) -> np.ndarray:
    return robot_masks(env, [camera])[0]


# ------------------------------------------------------------------------------------------- frames
@needs_gl
@pytest.mark.parametrize("env_id", TEO_FIRST)
def test_every_camera_renders_the_robot_filling_the_frame(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=W, height=H)
    env.reset(seed=0)
    model = env.unwrapped.task.model
    assert env.unwrapped._camera == model.camera(rendering.DEFAULT_CAMERA).id
    for camera, mask in zip(CAMERAS, robot_masks(env, CAMERAS)):
        assert model.camera(camera).id >= 0
        rows = np.flatnonzero(mask.any(axis=1))
        assert mask.mean() > 0.01, f"{camera}: robot covers {mask.mean():.3%} of the frame"
        # the robot spans a good part of the frame height and is not cut off at the top or bottom
        assert rows[-1] - rows[0] > 0.45 * H, (camera, rows[0], rows[-1])
        assert rows[0] > 0 and rows[-1] < H - 1, (camera, rows[0], rows[-1])
        cols = np.flatnonzero(mask.any(axis=0))
        assert abs(0.5 * (cols[0] + cols[-1]) - W / 2) < 0.2 * W, (camera, cols[0], cols[-1])
    frame = env.render()
    assert frame.shape == (H, W, 3) and frame.dtype == np.uint8
    env.close()


@needs_gl
@pytest.mark.parametrize("env_id", ANKLE_FIRST)
def test_frames_follow_the_pose(env_id):
    """Two different states give frames that differ, mostly where the robot is."""
    camera = -1 if "TEO" in env_id else "side"  # a world-fixed view (TEO's cameras follow its CoM)
    env = gym.make(env_id, render_mode="rgb_array", width=W, height=H, render_camera=camera)
    env.reset(seed=0)
    before, mask0 = env.render().astype(int), robot_mask(env, camera)
    qpos0 = env.unwrapped.core.sim.qpos()[0].copy()
    task = env.unwrapped.task
    hold = getattr(task, "nominal_action", np.zeros(env.action_space.shape))  # TEO: near its stance
    scale = 0.3 if hasattr(task, "nominal_action") else 1.0
    for _ in range(40):
        env.step(np.clip(hold + scale * np.ones(env.action_space.shape), -1, 1))  # a steady push off the pose
    after, mask1 = env.render().astype(int), robot_mask(env, camera)
    assert np.abs(env.unwrapped.core.sim.qpos()[0] - qpos0).max() > 0.02  # the pose moved on
    changed = np.abs(after - before).sum(axis=2) > 30
    robot = mask0 | mask1
    assert (mask0 != mask1).any()
    assert changed[robot].mean() > 0.05
    # most changed pixels are robot pixels (the rest: shadows, reflections, a camera following the CoM)
    assert (changed & robot).sum() > 0.5 * changed.sum()
    env.close()


@pytest.mark.slow
@needs_gl
def test_frame_centre_is_not_background():
    env = gym.make("biped_envs/TEOBalance-v0", render_mode="rgb_array", width=W, height=H)
    env.reset(seed=0)
    mask = robot_mask(env, "track")
    assert mask[H // 4: 3 * H // 4, 2 * W // 5: 3 * W // 5].mean() > 0.5
    env.close()


@needs_gl
@pytest.mark.parametrize("camera", [-1, pytest.param(1, marks=pytest.mark.slow),
                                    pytest.param("front", marks=pytest.mark.slow)])
def test_camera_by_name_or_id(camera):
    env = gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array", width=W, height=H,
                   render_camera=camera)
    env.reset(seed=0)
    assert env.render().shape == (H, W, 3)
    env.close()


@pytest.mark.parametrize("kwargs, error", [
    ({"render_camera": "top"}, ValueError), ({"render_camera": 7}, ValueError),
    ({"render_camera": 1.5}, TypeError), ({"render_mode": "video"}, ValueError),
    ({"width": 5000}, ValueError), ({"height": 0}, ValueError), ({"width": 64.0}, TypeError),
])
def test_bad_render_kwargs_fail_at_construction(kwargs, error):
    with pytest.raises(error) as info:
        gym.make("biped_envs/AnklePrototype-v0", **{"render_mode": "rgb_array", **kwargs})
    name = next(iter(kwargs))
    assert name in str(info.value)


def test_human_mode_without_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if not sys.platform.startswith("linux"):
        pytest.skip("the display check applies to Linux")
    with pytest.raises(RuntimeError, match="needs a display"):
        gym.make("biped_envs/TEOBalance-v0", render_mode="human")
    assert "human" not in gym.make("biped_envs/AnklePrototype-v0").unwrapped.metadata["render_modes"]


def test_metadata_lists_the_modes_that_work_here():
    """Class: every mode the class implements (render_fps is per task); instance: the modes usable in this
    process, in the class's order, and exactly those its construction accepts."""
    from biped_envs.env import BipedEnv

    assert BipedEnv.metadata["render_modes"] == list(rendering.RENDER_MODES)
    assert BipedEnv.metadata["render_fps"] is None
    env = gym.make("biped_envs/TEOBalance-v0")
    meta = env.unwrapped.metadata
    assert meta["render_modes"] == rendering.available_render_modes()
    assert meta["render_modes"] == [m for m in rendering.RENDER_MODES if m in meta["render_modes"]]
    assert meta["render_fps"] == round(1 / env.unwrapped.task.dt) == 50
    assert ("human" in meta["render_modes"]) == rendering.display_available()
    assert ("rgb_array" in meta["render_modes"]) == (gl.offscreen_problem() is None)
    if "rgb_array" in meta["render_modes"]:
        gym.make("biped_envs/AnklePrototype-v0", render_mode="rgb_array").close()
    for mode in set(rendering.RENDER_MODES) - set(meta["render_modes"]):
        with pytest.raises(RuntimeError):
            gym.make("biped_envs/AnklePrototype-v0", render_mode=mode)
    env.close()


# ------------------------------------------------------------------------------------------ overlay
@needs_gl
@pytest.mark.parametrize("env_id", TEO_FIRST)
def test_overlay_draws_zmp_and_support_polygon(env_id):
    frames = {}
    for overlay in (False, True):
        env = gym.make(env_id, render_mode="rgb_array", width=2 * W, height=2 * H, render_overlay=overlay)
        env.reset(seed=0)
        values = rendering.overlay_values(env.unwrapped.task, _forward(env), env.unwrapped.core.sim.sensordata[0])
        frames[overlay] = env.render().astype(int)
        env.close()
    # the support polygon is the sole rectangle(s): 4 vertices per loaded foot at most, around the ZMP
    poly = values["support_polygon"]
    assert 3 <= len(poly) <= 8
    assert values["zmp_valid"] and values["zmp_margin"] > 0
    diff = np.abs(frames[True] - frames[False]).sum(axis=2) > 60
    assert diff.mean() > 0.002
    yellow = (frames[True][..., 0] > 200) & (frames[True][..., 1] > 170) & (frames[True][..., 2] < 90)
    yellow_before = (frames[False][..., 0] > 200) & (frames[False][..., 1] > 170) & (frames[False][..., 2] < 90)
    assert yellow.sum() > yellow_before.sum() + 10


def _forward(env: gym.Env) -> mujoco.MjData:
    base = env.unwrapped
    data = mujoco.MjData(base.task.model)
    mujoco.mj_setState(base.task.model, data, base.core.sim.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(base.task.model, data)
    return data


def test_scene_overlay_geoms_are_added():
    env = gym.make("biped_envs/TEOBalance-v0")
    env.reset(seed=0)
    values = rendering.overlay_values(env.unwrapped.task, _forward(env), env.unwrapped.core.sim.sensordata[0])
    scene = mujoco.MjvScene(env.unwrapped.task.model, maxgeom=100)
    rendering.draw_overlay(scene, values)
    k = len(values["support_polygon"])
    assert k >= 4  # both feet loaded in the nominal stance: a hull of the 8 sole corners
    assert scene.ngeom == k + 2 + 3  # edges, ZMP disc + pin, CoM sphere + line + ground dot
    zmp_geom = scene.geoms[k]
    np.testing.assert_allclose(zmp_geom.pos[:2], values["zmp"], atol=1e-6)
    env.close()


# -------------------------------------------------------------------------------------------- pushes
PUSH = {"push_schedule": [0.2, 20.0, 0.0]}  # 20 N s forward on TEO's pelvis over 0.1 s: 200 N


def _pushed_teo(steps: int, **kwargs) -> gym.Env:
    env = gym.make("biped_envs/TEOBalance-v0", **PUSH, **kwargs)
    env.reset(seed=0)
    for _ in range(steps):
        env.step(env.unwrapped.task.nominal_action)
    return env


def _forward_pushed(env: gym.Env) -> mujoco.MjData:
    data = _forward(env)
    data.xfrc_applied[:] = env.unwrapped.core.sim.xfrc[0]
    return data


def test_push_arrow_shows_the_applied_force():
    env = _pushed_teo(12)   # t = 0.24 s: the push is on
    task, model = env.unwrapped.task, env.unwrapped.task.model
    data = _forward_pushed(env)
    values = rendering.overlay_values(task, data, env.unwrapped.core.sim.sensordata[0])
    pelvis = model.body("pelvis").id
    np.testing.assert_allclose(values["push_force"], [[200.0, 0.0, 0.0]])
    scale = rendering.push_arrow_scale(model)
    assert scale == pytest.approx(rendering.PUSH_LENGTH_PER_WEIGHT / (model.body_subtreemass[0] * 9.81), rel=1e-6)
    tail, tip = values["push_tail"][0], values["push_tip"][0]
    np.testing.assert_allclose(tip - tail, scale * values["push_force"][0])   # along the force, 2.7 mm/N on TEO
    # the tip touches the pelvis from behind, on the force's line through the pelvis CoM
    centre = data.xipos[pelvis]
    np.testing.assert_allclose(tip[1:], centre[1:], atol=1e-9)
    assert 0.05 < centre[0] - tip[0] < 0.3
    scene = mujoco.MjvScene(model, maxgeom=100)
    rendering.draw_overlay(scene, values)
    arrow = scene.geoms[scene.ngeom - 1]
    assert arrow.type == mujoco.mjtGeom.mjGEOM_ARROW
    # MuJoCo draws an arrow over half its size[2]: the connector is twice the arrow
    assert arrow.size[2] == pytest.approx(2 * np.linalg.norm(tip - tail), rel=1e-5)
    np.testing.assert_allclose(arrow.pos, tail, atol=1e-6)
    env.close()
    after = _pushed_teo(20)   # t = 0.4 s: the push is over
    values = rendering.overlay_values(task, _forward_pushed(after), after.unwrapped.core.sim.sensordata[0])
    assert values["push_force"].shape == (0, 3)
    after.close()


def _magenta(frame: np.ndarray) -> int:
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(((r > 170) & (g < 110) & (b > 150)).sum())


@needs_gl
def test_push_arrow_is_drawn_in_the_frame():
    frames = {}
    for steps in (12, 20):
        env = _pushed_teo(steps, render_mode="rgb_array", width=2 * W, height=2 * H, render_camera="side",
                          render_overlay=True)
        frames[steps] = env.render()
        env.close()
    assert _magenta(frames[12]) > 50 and _magenta(frames[20]) == 0


# ------------------------------------------------------------------------------------------- vector
@needs_gl
def test_vector_env_renders_the_chosen_row():
    env_id, seed = "biped_envs/DoublePendulum-v0", 3
    venv = gym.make_vec(env_id, num_envs=3, render_mode="rgb_array", width=W, height=H, render_row=2)
    venv.reset(seed=seed)
    single = gym.make(env_id, render_mode="rgb_array", width=W, height=H)
    single.reset(seed=seed + 2)
    rng = np.random.default_rng(0)
    for _ in range(10):
        actions = rng.uniform(-1, 1, size=(3,) + single.action_space.shape)
        venv.step(actions)
        single.step(actions[2])
    row2 = venv.render()
    np.testing.assert_array_equal(row2, single.render())
    venv.render_row = 0
    assert np.abs(venv.render().astype(int) - row2).sum() > 0
    venv.close()
    single.close()
    with pytest.raises(ValueError, match="render_row"):
        gym.make_vec(env_id, num_envs=2, render_mode="rgb_array", render_row=2)
    with pytest.raises(ValueError, match="render_mode"):
        gym.make_vec(env_id, num_envs=2, render_mode="human")


# -------------------------------------------------------------------------------------------- video
@pytest.mark.slow
@needs_gl
def test_eval_video_writes_a_readable_mp4(tmp_path):
    imageio = pytest.importorskip("imageio.v2")
    pytest.importorskip("imageio_ffmpeg")
    from agents.cli import main

    path = tmp_path / "ankle.mp4"
    json_path = tmp_path / "result.json"
    assert main(["eval", "--env", "biped_envs/AnklePrototype-v0", "--episodes", "2", "--num-envs", "2",
                 "--env-kwargs", "episode_seconds=0.5", "--video", str(path), "--json", str(json_path),
                 "--quiet"]) == 0
    import json
    result = json.loads(json_path.read_text())
    length = result["per_episode"][0]["length"]
    dt = gym.make("biped_envs/AnklePrototype-v0").unwrapped.task.dt
    reader = imageio.get_reader(str(path), format="FFMPEG")
    fps = reader.get_meta_data()["fps"]
    frames = [f for f in reader]
    reader.close()
    # video time = simulation time: the reset frame and one per 1/fps s (one per step at the control rate)
    assert fps in (pytest.approx(30), pytest.approx(1.0 / dt))
    assert result["video_frames"] == len(frames) == math.floor(length * dt * fps + 1e-6) + 1
    assert frames[0].shape == (480, 640, 3)
    assert np.abs(frames[-1].astype(int) - frames[0]).mean() > 0.1  # the pendulum moved


@needs_gl  # the current agents/evaluate.py makes its renderer before it checks the path
def test_eval_video_rejects_a_non_mp4_path(tmp_path):
    from agents.evaluate import evaluate
    with pytest.raises(ValueError, match=r"\.mp4"):
        evaluate("biped_envs/AnklePrototype-v0", lambda env: None, 1, video=tmp_path / "x.gif")


def test_every_cli_option_documents_its_default():
    import argparse

    from agents.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        if name == "bench":  # owned and documented elsewhere
            continue
        options = [a for a in p._actions if a.option_strings and a.dest != "help"]
        assert all(a.help for a in options), name
        text = p.format_help()
        assert text.count("(default:") == len(options), (name, text)


# -------------------------------------------------------------------------------------------- human
def _free_display() -> int:
    for n in range(90, 140):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            return n
    raise RuntimeError("no free X display number")


@pytest.mark.slow
def test_human_viewer_opens_and_draws_under_xvfb(tmp_path):
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    n = _free_display()
    server = subprocess.Popen([xvfb, f":{n}", "-screen", "0", "800x600x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(50):
            if Path(f"/tmp/.X11-unix/X{n}").exists():
                break
            time.sleep(0.1)
        script = textwrap.dedent("""
            import gymnasium as gym, numpy as np, biped_envs
            env = gym.make("biped_envs/TEOBalance-v0", render_mode="human")
            env.reset(seed=0)
            viewer = env.unwrapped._viewer
            assert viewer is not None and viewer.is_running
            for _ in range(10):
                env.step(env.unwrapped.task.nominal_action)
            assert viewer._viewer.user_scn.ngeom >= 5, viewer._viewer.user_scn.ngeom
            env.close()
            print("VIEWER-OK")
        """)
        environ = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
        environ["DISPLAY"] = f":{n}"
        run = subprocess.run([sys.executable, "-c", script], env=environ, capture_output=True, text=True,
                             timeout=120)
        if run.returncode != 0 and ("GLFW" in run.stderr or "GLX" in run.stderr or "OpenGL" in run.stderr):
            pytest.skip(f"no GL context under Xvfb: {run.stderr.strip().splitlines()[-1]}")
        assert "VIEWER-OK" in run.stdout, run.stdout + run.stderr
    finally:
        server.terminate()
        server.wait(timeout=10)


# --------------------------------------------------------------------------------- physics identity
def _strip_visual(xml: str) -> str:
    """The MJCF text without its geoms of class "visual" (comments dropped, all else verbatim)."""
    root = ET.fromstring(xml)
    removed = 0
    for parent in root.iter():
        for child in list(parent):
            if child.tag == "geom" and child.get("class") == "visual":
                parent.remove(child)
                removed += 1
    assert removed > 0
    return ET.tostring(root, encoding="unicode")


def _rollout(model: mujoco.MjModel, steps: int, seed: int) -> np.ndarray:
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    rng = np.random.default_rng(seed)
    out = []
    for i in range(steps):
        if i % 10 == 0:
            data.ctrl[:] = np.clip(data.ctrl + rng.normal(0, 0.05, model.nu), -1, 1)
        mujoco.mj_step(model, data)
        out.append(np.concatenate([data.qpos, data.qvel, data.sensordata]))
    return np.array(out)


@pytest.mark.parametrize("platform", ["ankle_foot", "dip", "teo_rigid", "teo_trunk"])
def test_visual_geoms_leave_the_physics_bit_identical(platform, monkeypatch, tmp_path):
    """The models with and without their visual geoms step bit-identically (contacts included), and
    every visual geom is contact-free and in the visual group."""
    def build():
        if platform == "ankle_foot":
            return ankle.build_ankle_model.__wrapped__(ankle.AnkleParams(base="foot"))
        if platform == "dip":
            return dip.build_dip_model.__wrapped__(dip.DIPParams())
        return teo.build_teo_model.__wrapped__("rigid" if platform == "teo_rigid" else "trunk_joints")

    full = build()
    visual = [g for g in range(full.ngeom) if full.geom_group[g] == 2]
    assert visual and all(full.geom_contype[g] == 0 and full.geom_conaffinity[g] == 0 for g in visual)
    colliding = int(np.sum((full.geom_contype != 0) | (full.geom_conaffinity != 0)))

    if platform.startswith("teo"):
        stripped_file = tmp_path / "teo.xml"
        stripped_file.write_text(_strip_visual(teo.TEO_ASSET.read_text()))
        monkeypatch.setattr(teo, "TEO_ASSET", stripped_file)
    else:
        original = ankle._asset
        monkeypatch.setattr(ankle, "_asset", lambda name: _strip_visual(original(name)))
        monkeypatch.setattr(dip, "_asset", lambda name: _strip_visual(original(name)))
    bare = build()
    assert bare.ngeom < full.ngeom
    assert int(np.sum((bare.geom_contype != 0) | (bare.geom_conaffinity != 0))) == colliding
    for field in ("body_mass", "body_inertia", "body_ipos", "body_iquat", "dof_armature", "dof_damping"):
        np.testing.assert_array_equal(getattr(full, field), getattr(bare, field), err_msg=field)
    a, b = _rollout(full, 400, 0), _rollout(bare, 400, 0)
    assert np.isfinite(a).all()
    np.testing.assert_array_equal(a, b)
