"""Drawing an env's state: offscreen frames (``rgb_array``), the interactive viewer (``human``) and the
ZMP / support-polygon overlay.

Cameras. Every model asset defines three cameras: ``track`` (the default, :data:`DEFAULT_CAMERA`:
a 3/4 front view; on TEO it follows the CoM, ``mode="trackcom"``), ``side`` (from the robot's right,
looking along +y, x forward to the right of the image) and ``front`` (looking along -x at the robot's
front). ``render_camera`` takes one of these names, any other camera name or id of the model, or -1
for MuJoCo's free camera.

Colours of the visual geoms (group 2, contact-free, massless; collision shells are group 3, hidden):
legs light grey (TEO's right leg lighter, its left leg bluish), joint housings dark grey, feet orange on
black soles, force/torque sensors red (TEO's ankle JR3s; the pendulums' force plate), pelvis dark blue,
torso and the double pendulum's trunk blue, TEO's head white.

Overlay (``render_overlay=True``), drawn as decor geoms added to the scene after
:func:`mujoco.mjv_updateScene` (``Renderer.scene`` offscreen, ``Handle.user_scn`` in the viewer):

* the support polygon: the convex hull of the loaded soles (Vukobratovic and Borovac 2004, "Zero-moment
  point — thirty five years of its life", Int. J. Humanoid Robotics 1(1)) as yellow edges on the floor; the task's
  ``readouts()["support_polygon"]`` where the task has it (TEO), else the sole rectangle of each foot of
  the task's :class:`~biped_envs.robots.spec.RobotSpec` (the pendulums' one foot);
* the ZMP of the task's ``zmp()`` (the centre of pressure of the ground reaction, same paper): a
  green disc with a vertical pin (visible where a foot covers it) inside the support polygon, red outside
  (signed margin < 0), absent while not valid (no load);
* the CoM (whole model, ``MjData.subtree_com[0]``) with a blue vertical line to its ground projection;
* pushes: a magenta arrow for each body with a nonzero applied force (``xfrc_applied``, the world-frame
  force on the body's CoM during the step just taken: the task's pushes), pointing along the force at the
  body, its tip where the force's line through the CoM meets the body's surface. Its length is proportional
  to the force, :func:`push_arrow_scale` m/N: :data:`PUSH_LENGTH_PER_WEIGHT` m for a force equal to the
  model's weight (TEO 2.74 mm/N: 200 N = 0.55 m; the double pendulum 2.09, the ankle prototype 11.6,
  HOAP-3 17.4 mm/N), so that each robot's usual pushes show at a readable size.

The ZMP and the polygon come from the env's sensordata (the values the task scores), the geometry from
the env's full physics state copied into a private ``MjData`` (the applied forces from the sim's
``xfrc`` rows); rendering never touches the simulation.

Offscreen quality (:class:`RenderSettings`): :data:`FULL_QUALITY` draws what the model asks for (shadows,
reflections, 4x multisampling); :data:`FAST_QUALITY` (videos, :mod:`biped_envs.video`) turns off shadows,
reflections and multisampling, the costs of software (CPU) OpenGL, and halves the facets of the built-in
shapes: about 10x less CPU per frame there (TEO at 640x480 on EGL/llvmpipe: 17 ms instead of 200 ms).
Where no OpenGL platform works, creating a renderer raises a one-line :class:`RuntimeError`
(:mod:`biped_envs.gl`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from . import gl
from .physics import sole_corners
from .tasks.base import Task

DEFAULT_CAMERA = "track"
FREE_CAMERA = -1
RENDER_MODES = ("human", "rgb_array")

SUPPORT_RGBA = np.array([1.0, 0.85, 0.1, 1.0], dtype=np.float32)
ZMP_INSIDE_RGBA = np.array([0.1, 0.85, 0.2, 1.0], dtype=np.float32)
ZMP_OUTSIDE_RGBA = np.array([0.95, 0.1, 0.1, 1.0], dtype=np.float32)
COM_RGBA = np.array([0.15, 0.35, 1.0, 1.0], dtype=np.float32)
PUSH_RGBA = np.array([0.95, 0.15, 0.85, 1.0], dtype=np.float32)
FLOOR_LIFT = 0.003      # m above the sole plane, so that overlay geoms are not hidden by the floor
EDGE_WIDTH = 0.006      # m, support-polygon edge capsule radius
ZMP_RADIUS = 0.025      # m
COM_RADIUS = 0.02       # m
ZMP_PIN = 0.15          # m, height of the vertical pin on the ZMP disc
PUSH_LENGTH_PER_WEIGHT = 1.5  # m of push arrow for a force equal to the model's weight (see push_arrow_scale)
PUSH_MIN_FORCE = 1e-9   # N; smaller applied forces draw no arrow


@dataclass(frozen=True)
class RenderSettings:
    """What an offscreen renderer draws: the scene's render flags, and ``<visual><quality>`` values read once,
    when the GL context is made (None keeps the model's): the offscreen buffer's multisamples, the shadow-map
    size, and the slices / stacks of the built-in spheres, capsules and cylinders."""

    shadows: bool = True
    reflections: bool = True
    skybox: bool = True
    haze: bool = True
    offsamples: int | None = None
    shadowsize: int | None = None
    numslices: int | None = None
    numstacks: int | None = None

    def flags(self) -> dict[int, bool]:
        """``mjtRndFlag`` -> on/off for ``MjvScene.flags``."""
        f = mujoco.mjtRndFlag
        return {f.mjRND_SHADOW: self.shadows, f.mjRND_REFLECTION: self.reflections,
                f.mjRND_SKYBOX: self.skybox, f.mjRND_HAZE: self.haze}

    def quality(self) -> dict[str, int]:
        """``MjModel.vis.quality`` field -> value, for the fields these settings replace."""
        fields = ("offsamples", "shadowsize", "numslices", "numstacks")
        return {name: getattr(self, name) for name in fields if getattr(self, name) is not None}


#: the model's own look (shadows, reflections, its multisampling): ``render_mode="rgb_array"``, snapshots
FULL_QUALITY = RenderSettings()
#: videos: no shadows, reflections or multisampling (the costs of CPU OpenGL: 10x per 640x480 TEO frame), built-in
#: shapes of 14 x 8 facets instead of 28 x 16 (15 % less, alike at 640x480); sky and haze kept (about 1 ms)
FAST_QUALITY = RenderSettings(shadows=False, reflections=False, offsamples=0, shadowsize=0, numslices=14, numstacks=8)


def resolve_camera(model: mujoco.MjModel, camera: str | int | None) -> int:
    """Camera id for ``camera`` (name, id or -1 = free camera); ``None`` is :data:`DEFAULT_CAMERA`
    (else the model's first camera, or the free camera for a model without cameras).

    Raises:
        ValueError: for a name the model lacks or an id outside [-1, ncam), listing the cameras.
    """
    names = [model.camera(i).name for i in range(model.ncam)]
    if camera is None:
        return names.index(DEFAULT_CAMERA) if DEFAULT_CAMERA in names else (0 if names else FREE_CAMERA)
    if isinstance(camera, (bool, np.bool_)):
        raise TypeError(f"render_camera={camera!r} must be a camera name or an integer id")
    if isinstance(camera, (int, np.integer)):
        if not FREE_CAMERA <= int(camera) < model.ncam:
            raise ValueError(f"render_camera={camera} is out of range; allowed: -1 (free camera) to "
                             f"{model.ncam - 1}, or a name in {names}")
        return int(camera)
    if isinstance(camera, str):
        if camera not in names:
            raise ValueError(f"render_camera={camera!r} is not a camera of this model; "
                             f"choose one of {names} or an integer id (-1 = free camera)")
        return names.index(camera)
    raise TypeError(f"render_camera={camera!r} must be a camera name or an integer id, "
                    f"not {type(camera).__name__}")


def check_render_args(model: mujoco.MjModel, render_mode: str | None, width: int, height: int,
                      camera: str | int | None, allowed_modes: tuple[str, ...] = RENDER_MODES) -> int:
    """Validate the render kwargs at construction; return the camera id.

    Raises:
        ValueError: an unknown ``render_mode``, a frame size outside 1..the model's offscreen buffer
            (``<visual><global offwidth offheight>``), an unknown camera, or ``"human"`` without a display.
    """
    if render_mode not in (None,) + tuple(allowed_modes):
        raise ValueError(f"render_mode={render_mode!r} is not allowed; choose None or one of {list(allowed_modes)}")
    check_frame_size(model, width, height)
    camera_id = resolve_camera(model, camera)
    if render_mode == "human":
        check_display()
    elif render_mode == "rgb_array":
        gl.check_offscreen()
    return camera_id


def check_frame_size(model: mujoco.MjModel, width: int, height: int) -> None:
    """Raise unless ``width`` x ``height`` are integers in 1..the model's offscreen buffer
    (``<visual><global offwidth offheight>``)."""
    limits = {"width": model.vis.global_.offwidth, "height": model.vis.global_.offheight}
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f"{name}={value!r} must be an integer number of pixels")
        if not 1 <= value <= limits[name]:
            raise ValueError(f"{name}={value} is not allowed; choose 1 to {limits[name]} pixels "
                             f"(the model's offscreen buffer)")


def display_available() -> bool:
    """Whether a window can be opened (on Linux: DISPLAY or WAYLAND_DISPLAY is set)."""
    return gl.has_display()


def available_render_modes(allowed: tuple[str, ...] = RENDER_MODES) -> list[str]:
    """The modes of ``allowed`` (in its order) this process can render: ``human`` where a display exists,
    ``rgb_array`` where an offscreen OpenGL platform loads (:func:`biped_envs.gl.offscreen_problem`)."""
    works = {"human": display_available(), "rgb_array": gl.offscreen_problem() is None}
    return [mode for mode in allowed if works[mode]]


def check_display() -> None:
    """Raise a clear error where MuJoCo's interactive viewer cannot open a window."""
    if not display_available():
        raise RuntimeError("render_mode='human' needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                           "use render_mode='rgb_array' (with MUJOCO_GL=egl) for headless frames, "
                           "or run under a virtual display such as Xvfb")


def overlay_values(task: Task, data: mujoco.MjData, sensordata: np.ndarray) -> dict[str, Any]:
    """ZMP (2,), its validity and margin, the support polygon (K, 2), its height, the CoM (3,) and the
    push arrows (:func:`push_arrows`: ``push_tail``, ``push_tip``, ``push_force``, each (P, 3)).

    ``sensordata`` is one row (nsensordata,) of the env's sensors; ``data`` holds the same state after
    ``mj_forward`` (for the sole poses of tasks without ``readouts``) and the step's ``xfrc_applied``.
    """
    rows = np.asarray(sensordata, dtype=float)[None]
    feet = task.spec.feet
    sole_z = float(min(data.site(f.sole_site).xpos[2] for f in feet))
    if hasattr(task, "readouts"):
        r = task.readouts(rows)
        zmp, valid, margin = r["zmp"][0], bool(r["zmp_valid"][0]), float(r["zmp_margin"][0])
        polygon = r["support_polygon"][0][: int(r["support_count"][0])]
    else:
        zmp_b, valid_b, margin_b, _ = task.zmp(rows)
        zmp, valid, margin = zmp_b[0], bool(valid_b[0]), float(margin_b[0])
        corners = []
        for foot in feet:
            site = data.site(foot.sole_site)
            xaxis = site.xmat.reshape(3, 3)[:, 0]
            corners.append(sole_corners(site.xpos[:2], np.arctan2(xaxis[1], xaxis[0]), foot.length, foot.width))
        polygon = corners[0] if len(corners) == 1 else np.concatenate(corners)
    return {"zmp": np.asarray(zmp, dtype=float), "zmp_valid": valid, "zmp_margin": margin,
            "support_polygon": np.asarray(polygon, dtype=float), "floor_z": sole_z,
            "com": data.subtree_com[0].copy(), **push_arrows(task.model, data)}


def push_arrow_scale(model: mujoco.MjModel) -> float:
    """Push-arrow length per force, m/N: :data:`PUSH_LENGTH_PER_WEIGHT` / (model mass x |gravity|)."""
    gravity = float(np.linalg.norm(model.opt.gravity)) or 9.81
    return PUSH_LENGTH_PER_WEIGHT / (float(model.body_subtreemass[0]) * gravity)


def push_arrows(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, np.ndarray]:
    """One arrow per body with a nonzero applied force (``data.xfrc_applied[:, :3]``, world frame, on the
    body's CoM): ``push_force`` (P, 3) N, and ``push_tail`` / ``push_tip`` (P, 3) m. The arrow points along
    the force at the body: its tip where the force's line through the CoM enters the body's visible geoms
    (:func:`_entry_point`), its length the force times :func:`push_arrow_scale`."""
    force = data.xfrc_applied[:, :3]
    bodies = np.flatnonzero(np.linalg.norm(force, axis=1) > PUSH_MIN_FORCE)
    scale = push_arrow_scale(model) if bodies.size else 0.0
    tails, tips = [], []
    for b in bodies:
        f = force[b]
        tip = _entry_point(model, data, int(b), f / np.linalg.norm(f))
        tips.append(tip)
        tails.append(tip - scale * f)
    shape = (len(bodies), 3)
    return {"push_force": force[bodies].copy().reshape(shape), "push_tail": np.asarray(tails).reshape(shape),
            "push_tip": np.asarray(tips).reshape(shape)}


def _add_geom(scene: mujoco.MjvScene) -> mujoco.MjvGeom | None:
    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    scene.ngeom += 1
    return geom


def _connector(scene: mujoco.MjvScene, kind: int, width: float, a: np.ndarray, b: np.ndarray,
               rgba: np.ndarray) -> None:
    geom = _add_geom(scene)
    if geom is None:
        return
    mujoco.mjv_initGeom(geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
    mujoco.mjv_connector(geom, kind, width, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    geom.category = mujoco.mjtCatBit.mjCAT_DECOR


def _marker(scene: mujoco.MjvScene, kind: int, size: tuple[float, float, float], pos: np.ndarray,
            rgba: np.ndarray) -> None:
    geom = _add_geom(scene)
    if geom is None:
        return
    mujoco.mjv_initGeom(geom, kind, np.asarray(size, dtype=float), np.asarray(pos, dtype=float),
                        np.eye(3).ravel(), rgba)
    geom.category = mujoco.mjtCatBit.mjCAT_DECOR


_RAY_TYPES = {int(t) for t in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
                                mujoco.mjtGeom.mjGEOM_ELLIPSOID, mujoco.mjtGeom.mjGEOM_CYLINDER,
                                mujoco.mjtGeom.mjGEOM_BOX)}


def _entry_point(model: mujoco.MjModel, data: mujoco.MjData, body: int, direction: np.ndarray) -> np.ndarray:
    """Where the line through ``body``'s CoM along the unit ``direction``, coming from behind (-direction),
    first meets one of the body's visible primitive geoms (groups 0-2); the CoM where it meets none."""
    centre = data.xipos[body]
    geoms = [g for g in np.flatnonzero((model.geom_bodyid == body) & (model.geom_group <= 2))
             if int(model.geom_type[g]) in _RAY_TYPES]
    far = sum(float(np.linalg.norm(data.geom_xpos[g] - centre) + model.geom_rbound[g]) for g in geoms) + 1.0
    start = centre - far * direction
    hits = [mujoco.mju_rayGeom(data.geom_xpos[g], data.geom_xmat[g], model.geom_size[g], start, direction,
                               int(model.geom_type[g])) for g in geoms]
    hits = [x for x in hits if x >= 0.0]
    return start + min(hits) * direction if hits else centre.copy()


def _arrow(scene: mujoco.MjvScene, width: float, tail: np.ndarray, tip: np.ndarray, rgba: np.ndarray) -> None:
    """An arrow drawn from ``tail`` to ``tip``. MuJoCo's renderer draws an ``mjGEOM_ARROW`` over half its
    ``size[2]`` (render_gl3.c: a cylinder of size[2]/3, a cone of size[2]/6), the connector's length:
    the connector goes to twice the tip."""
    tail = np.asarray(tail, dtype=float)
    _connector(scene, mujoco.mjtGeom.mjGEOM_ARROW, width, tail, tail + 2.0 * (np.asarray(tip, dtype=float) - tail),
               rgba)


def draw_overlay(scene: mujoco.MjvScene, values: dict[str, Any]) -> None:
    """Append the support polygon, ZMP and CoM geoms of :func:`overlay_values` to ``scene``."""
    z = values["floor_z"] + FLOOR_LIFT
    poly = values["support_polygon"]
    k = len(poly)
    for i in range(k if k > 2 else k - 1):
        a, b = poly[i], poly[(i + 1) % k]
        _connector(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, EDGE_WIDTH, np.r_[a, z], np.r_[b, z], SUPPORT_RGBA)
    if values["zmp_valid"]:
        rgba = ZMP_INSIDE_RGBA if values["zmp_margin"] >= 0.0 else ZMP_OUTSIDE_RGBA
        base = np.r_[values["zmp"], z + 0.002]
        _marker(scene, mujoco.mjtGeom.mjGEOM_CYLINDER, (ZMP_RADIUS, ZMP_RADIUS, 0.004), base, rgba)
        # a pin above the disc, visible where a foot covers the ZMP
        _connector(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.25 * ZMP_RADIUS, base, base + [0, 0, ZMP_PIN], rgba)
    com = values["com"]
    _marker(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (COM_RADIUS,) * 3, com, COM_RGBA)
    _connector(scene, mujoco.mjtGeom.mjGEOM_LINE, 2.0, com, np.r_[com[:2], z], COM_RGBA)
    _marker(scene, mujoco.mjtGeom.mjGEOM_SPHERE, (0.5 * COM_RADIUS,) * 3, np.r_[com[:2], z], COM_RGBA)
    for tail, tip in zip(values.get("push_tail", ()), values.get("push_tip", ())):
        width = float(np.clip(0.06 * np.linalg.norm(tip - tail), 0.006, 0.025))
        _arrow(scene, width, tail, tip, PUSH_RGBA)


def _load_state(model: mujoco.MjModel, data: mujoco.MjData, state: np.ndarray,
                xfrc: np.ndarray | None = None) -> None:
    """``data`` := the full physics ``state`` after ``mj_forward``, with the applied wrenches ``xfrc``
    (nbody, 6) (zero where None)."""
    mujoco.mj_setState(model, data, np.asarray(state, dtype=float), mujoco.mjtState.mjSTATE_FULLPHYSICS)
    if xfrc is None:
        data.xfrc_applied[:] = 0.0
    else:
        data.xfrc_applied[:] = np.asarray(xfrc, dtype=float).reshape(model.nbody, 6)
    mujoco.mj_forward(model, data)


def offscreen_renderer(model: mujoco.MjModel, width: int, height: int,
                       settings: RenderSettings = FULL_QUALITY) -> mujoco.Renderer:
    """A :class:`mujoco.Renderer` drawing with ``settings``.

    Raises:
        RuntimeError: one line saying what to set or install, where no OpenGL context can be made
            (:mod:`biped_envs.gl`).
    """
    gl.check_offscreen()
    quality, wanted = model.vis.quality, settings.quality()
    saved = {name: getattr(quality, name) for name in wanted}
    try:  # the context reads these once, when it is made; the model keeps its own values
        for name, value in wanted.items():
            setattr(quality, name, value)
        renderer = mujoco.Renderer(model, width=width, height=height)
    except Exception as exc:  # a platform that loads but makes no context: EGL without a device, ...
        raise gl.context_error(exc) from exc
    finally:
        for name, value in saved.items():
            setattr(quality, name, value)
    for flag, on in settings.flags().items():
        renderer.scene.flags[flag] = on
    return renderer


class FrameRenderer:
    """Offscreen RGB frames of a task's state (``render_mode="rgb_array"``, videos), drawn with
    ``settings`` (default :data:`FULL_QUALITY`)."""

    def __init__(self, task: Task, width: int, height: int, camera: int, overlay: bool,
                 settings: RenderSettings = FULL_QUALITY):
        self.task, self.camera, self.overlay = task, camera, overlay
        self._renderer = offscreen_renderer(task.model, width, height, settings)
        self._data = mujoco.MjData(task.model)

    def frame(self, state: np.ndarray, sensordata: np.ndarray, xfrc: np.ndarray | None = None) -> np.ndarray:
        """(height, width, 3) uint8 image of ``state`` (full physics state) from the chosen camera; the
        overlay draws the applied forces ``xfrc`` ((nbody, 6), the sim row's ``xfrc``) as push arrows."""
        model, data = self.task.model, self._data
        _load_state(model, data, state, xfrc)
        self._renderer.update_scene(data, camera=self.camera)
        if self.overlay:
            draw_overlay(self._renderer.scene, overlay_values(self.task, data, sensordata))
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class HumanViewer:
    """MuJoCo's interactive viewer (:func:`mujoco.viewer.launch_passive`), shown at the env's real-time rate."""

    def __init__(self, task: Task, camera: int, overlay: bool, fps: float):
        import mujoco.viewer

        check_display()
        self.task, self.overlay, self.period = task, overlay, 1.0 / fps
        self._data = mujoco.MjData(task.model)
        self._viewer = mujoco.viewer.launch_passive(task.model, self._data, show_left_ui=False,
                                                    show_right_ui=False)
        if camera >= 0:
            self._viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self._viewer.cam.fixedcamid = camera
        self._last = 0.0

    @property
    def is_running(self) -> bool:
        return self._viewer is not None and self._viewer.is_running()

    def show(self, state: np.ndarray, sensordata: np.ndarray, xfrc: np.ndarray | None = None) -> None:
        """Draw ``state`` (push arrows from ``xfrc``, as :meth:`FrameRenderer.frame`); waits so that
        successive calls are at least one control period apart."""
        if not self.is_running:
            return
        with self._viewer.lock():
            _load_state(self.task.model, self._data, state, xfrc)
            scene = self._viewer.user_scn
            scene.ngeom = 0
            if self.overlay:
                draw_overlay(scene, overlay_values(self.task, self._data, sensordata))
        wait = self._last + self.period - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
        self._viewer.sync()
        self._last = time.perf_counter()

    def close(self, timeout: float = 5.0) -> None:
        """Close the window and wait for the viewer thread to stop (exiting before it does can crash)."""
        if self._viewer is None:
            return
        self._viewer.close()
        end = time.perf_counter() + timeout
        while self._viewer.is_running() and time.perf_counter() < end:
            time.sleep(0.02)
        self._viewer = None
