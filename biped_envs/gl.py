"""MuJoCo's OpenGL platform: chosen before ``mujoco`` is imported, and a one-line reason where none works.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported (``glfw``, the default, needs a display;
``egl`` and ``osmesa`` render headless). :func:`configure`, run by ``import biped_envs`` before anything
imports ``mujoco``, fills in a working choice where the user made none: on Linux without a display
(``DISPLAY`` and ``WAYLAND_DISPLAY`` unset) and without ``MUJOCO_GL``, the first of :data:`AUTO_ORDER`
whose platform library loads (``ctypes.CDLL``, a few milliseconds; no GL context is created at import), with
``PYOPENGL_PLATFORM`` to match. A user's ``MUJOCO_GL`` is never changed; a user's ``PYOPENGL_PLATFORM``
(``egl`` or ``osmesa``) restricts the choice to that platform. Nothing is chosen where ``mujoco`` was
imported first (it has read the variable already) or where neither library loads.

:func:`offscreen_problem` says in one line why offscreen frames cannot work in this process (and what to
set or install), or None; :func:`context_error` turns a failure to create the GL context into a
one-line :class:`RuntimeError`.
"""

from __future__ import annotations

import ctypes
import functools
import os
import sys
from typing import Callable, Mapping, MutableMapping

#: headless platforms tried in order where ``MUJOCO_GL`` is unset
AUTO_ORDER = ("egl", "osmesa")
#: platform -> shared-library names tried with ``ctypes.CDLL`` (the dynamic linker's search: ld.so.cache,
#: ``LD_LIBRARY_PATH``)
LIBRARIES: dict[str, tuple[str, ...]] = {
    "egl": ("libEGL.so.1", "libEGL.so"),
    "osmesa": ("libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"),
}
_STEMS = {"egl": "EGL", "osmesa": "OSMesa"}
_PACKAGES = {"egl": "libegl1", "osmesa": "libosmesa6"}   # Debian/Ubuntu packages providing them
_DISABLED = ("disable", "disabled", "off", "false", "0")
_NEED_DISPLAY = ("", "glfw", "glx", "enable", "enabled", "on", "true", "1")

#: what :func:`configure` did: ``chosen`` (the platform it set, or None), ``seen`` (``MUJOCO_GL`` as MuJoCo
#: reads it, None where unset), ``mujoco_first`` (``mujoco`` was imported before ``biped_envs``)
STATE: dict[str, object] = {"chosen": None, "seen": None, "mujoco_first": False, "configured": False}


@functools.lru_cache(maxsize=None)
def load_error(platform: str) -> str | None:
    """None where the platform library of ``platform`` (``"egl"`` / ``"osmesa"``) loads, else why not."""
    errors = []
    for name in LIBRARIES[platform]:
        try:
            ctypes.CDLL(name)
            return None
        except OSError as exc:
            errors.append(str(exc))
    return errors[0]


def library_loads(platform: str) -> bool:
    """Whether ``platform``'s shared library (libEGL, libOSMesa) can be loaded into this process."""
    return load_error(platform) is None


def has_display(environ: Mapping[str, str] | None = None, platform: str | None = None) -> bool:
    """Whether a window can be opened: always off Linux; on Linux where DISPLAY or WAYLAND_DISPLAY is set."""
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    return not platform.startswith("linux") or bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def choose(environ: Mapping[str, str], platform: str = sys.platform,
           loads: Callable[[str], bool] = library_loads) -> str | None:
    """The ``MUJOCO_GL`` value to set for ``environ``, or None to leave it alone: only on Linux without a
    display and without ``MUJOCO_GL``, the first of :data:`AUTO_ORDER` (or the user's ``PYOPENGL_PLATFORM``
    if it names one of them) for which ``loads(platform)`` holds."""
    if "MUJOCO_GL" in environ or has_display(environ, platform):
        return None
    pyopengl = environ.get("PYOPENGL_PLATFORM", "").strip().lower()
    candidates = AUTO_ORDER if not pyopengl else tuple(p for p in AUTO_ORDER if p == pyopengl)
    return next((p for p in candidates if loads(p)), None)


def configure(environ: MutableMapping[str, str] | None = None) -> str | None:
    """Set ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) in ``environ`` (default ``os.environ``) to
    :func:`choose`'s platform, unless ``mujoco`` is already imported; return the platform set, or None.
    Records what MuJoCo will read in :data:`STATE`."""
    environ = os.environ if environ is None else environ
    mujoco_first = "mujoco" in sys.modules
    chosen = None if mujoco_first else choose(environ)
    if chosen is not None:
        environ["MUJOCO_GL"] = chosen
        environ.setdefault("PYOPENGL_PLATFORM", chosen)
    STATE.update(chosen=chosen, seen=environ.get("MUJOCO_GL"), mujoco_first=mujoco_first, configured=True)
    return chosen


def _platform_seen() -> str:
    """``MUJOCO_GL`` as MuJoCo read it (lower case, '' where unset)."""
    seen = STATE["seen"] if STATE["configured"] else os.environ.get("MUJOCO_GL")
    return str(seen or "").strip().lower()


def _alternative(exclude: str) -> str:
    """A hint naming a headless platform that loads here (other than ``exclude``), else what to install."""
    for p in AUTO_ORDER:
        if p != exclude and library_loads(p):
            return f"set MUJOCO_GL={p} (lib{_STEMS[p]} loads here)"
    return ("install a headless OpenGL platform (apt-get install libegl1, or libosmesa6) and set "
            "MUJOCO_GL=egl or MUJOCO_GL=osmesa")


def offscreen_problem() -> str | None:
    """One line saying why this process cannot render offscreen frames, and what to set or install;
    None where it should work (the platform library loads, or a display exists for GLFW/GLX)."""
    gl = _platform_seen()
    shown = f"MUJOCO_GL={gl}" if gl else "MUJOCO_GL unset"
    if gl in _DISABLED:
        return f"offscreen rendering is disabled ({shown}); unset it or {_alternative('')}"
    if gl in LIBRARIES:
        error = load_error(gl)
        if error is None:
            return None
        return f"offscreen rendering failed: {shown} but lib{_STEMS[gl]} cannot be loaded ({error}); " \
               f"apt-get install {_PACKAGES[gl]}, or {_alternative(gl)}"
    if gl in _NEED_DISPLAY and not has_display():
        before = " (mujoco was imported before biped_envs, too late to choose one)" if STATE["mujoco_first"] else ""
        return f"offscreen rendering failed: no display (DISPLAY unset) and {shown}{before}; {_alternative('')}"
    return None


def check_offscreen() -> None:
    """Raise :class:`RuntimeError` with :func:`offscreen_problem`'s line where offscreen rendering cannot work."""
    problem = offscreen_problem()
    if problem is not None:
        raise RuntimeError(problem)


def context_error(exc: BaseException) -> RuntimeError:
    """A one-line :class:`RuntimeError` for a failure to create the offscreen GL context (raise it ``from exc``)."""
    gl = _platform_seen()
    lines = str(exc).strip().splitlines()
    detail = f"{type(exc).__name__}: {lines[0][:200]}" if lines else type(exc).__name__
    return RuntimeError(f"offscreen rendering failed: no OpenGL context with MUJOCO_GL={gl or 'unset'} ({detail}); "
                        f"{_alternative(gl)}")
