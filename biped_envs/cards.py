"""Environment cards: one Markdown page per registered id (:data:`biped_envs.ENV_IDS`), generated from the code.

::

    python -m biped_envs.cards --out docs/envs                  # the cards and the index (cheap, deterministic)
    python -m biped_envs.cards --out docs/envs --renders        # + one still per id (docs/images/envs/<slug>.png)
    python -m biped_envs.cards --out docs/envs --baselines      # + rerun the classical baselines (baselines.json)

A card has Gymnasium's documentation sections, each read from the env rather than copied by hand:

* description: the registry's one-line description and the task module's docstring;
* action space: the Box, the task's ``controls`` docstring and one row per action component (its actuator, kind and
  what ctrl = +-1 means, read from the compiled ``MjModel``; the nominal action);
* observation space: ``env.unwrapped.obs_layout`` (block, slice, size) with the units and meaning of each block
  (:data:`BLOCK_MEANINGS`, checked by the tests to cover every registered env) and the joint order;
* rewards: the terms, weights and scales of the env's settings (its ``configs/envs/*.yaml``, with the file's
  comments), each term's definition taken from the task docstrings;
* starting state: the settings that shape the reset, the model's keyframes and the spread of the initial joint
  angles over seeded resets;
* episode end: the termination paragraph of the task docstrings, the fall thresholds of the settings, the boolean
  ``info`` flags, the physics-error check of :mod:`biped_envs.core` and the truncation (``max_steps * dt``);
* arguments: every kwarg the task accepts (from its own "unknown argument" error), its default (the settings /
  parameter dataclasses of a default-built env, else the ``kwargs.pop`` default in the task's source) and the
  allowed values and requirements (the validation code's own messages for out-of-range probes);
* the classical baseline: ``biped eval`` of the env's default controller (:data:`BASELINE_POLICIES`) on a few seeded
  episodes, stored in ``baselines.json`` by ``--baselines`` (this module never imports ``agents``: it runs the CLI);
* version history.

Everything but the render and the baselines is cheap and deterministic, so a test compares the committed cards with
what :func:`generate` writes now.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import math
import re
import shutil
import subprocess
import sys
import textwrap
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import gymnasium as gym
import numpy as np

from . import ENV_IDS
from .config import config_path
from .factory import load_factory, make_env

#: the classical controller whose numbers each card shows (a ``biped eval --policy`` name)
BASELINE_POLICIES: dict[str, str] = {
    "biped_envs/AnklePrototype-v0": "model-matching",
    "biped_envs/DoublePendulum-v0": "model-matching",
    "biped_envs/TEOBalance-v0": "balance",
    "biped_envs/TEOSquat-v0": "squat",
    "biped_envs/HOAP3Walk-v0": "zmp-preview",
    "biped_envs/TEOWalk-v0": "zmp-preview",
    "biped_envs/HOAP3Joystick-v0": "zmp-preview",
    "biped_envs/TEOJoystick-v0": "zmp-preview",
}
BASELINE_EPISODES = 3
BASELINE_SEED = 0
BASELINES_FILE = "baselines.json"
#: seeded resets measured for the starting-state spread
RESET_SAMPLES = 20
#: control steps of the nominal action before the still is taken
RENDER_STEPS = 25

#: observation block -> (units, meaning); a block's elements follow the task's joint / axis order
BLOCK_MEANINGS: dict[str, tuple[str, str]] = {
    "q": ("rad", "joint angles (``jointpos`` sensors)"),
    "qd": ("rad/s", "joint velocities (``jointvel`` sensors)"),
    "r": ("rad", "reference joint angles (zero for ``task='balance'``)"),
    "rd": ("rad/s", "reference joint velocities"),
    "rdd": ("rad/s²", "reference joint accelerations"),
    "pelvis_height": ("m", "pelvis height above the floor"),
    "gravity": ("unit vector", "gravity direction in the IMU frame"),
    "gyro": ("rad/s", "IMU angular velocity (IMU frame)"),
    "com": ("m", "CoM relative to the mid-feet point (balance, squat) or to the stance sole centre, heading frame "
            "(walk)"),
    "com_vel": ("m/s", "CoM velocity (world axes; heading frame for the walk)"),
    "foot_force": ("1 (of m g)", "normal force per foot over the robot's weight: right, left"),
    "reference": ("m, m/s, m/s²", "CoM-height reference above the mid-feet point, its rate and acceleration"),
    "phase": ("one-hot", "gait phase: double support, single left, single right, final stance"),
    "time_in_phase": ("s", "time since the current phase began"),
    "next_footsteps": ("m, m, rad", "the next two planned footsteps (x, y, yaw each), heading frame"),
    "zmp": ("m", "measured ZMP (x, y), heading frame"),
    "zmp_reference": ("m", "the pattern's ZMP reference (x, y), heading frame"),
    "com_reference": ("m", "the pattern's CoM reference (x, y, z), heading frame"),
    "feet_reference": ("m, rad", "the pattern's feet: right x, y, z, left x, y, z, right yaw, left yaw"),
    "emulator_q": ("rad, m", "torso-emulator joints (yaw, fore-aft, vertical, lateral)"),
    "emulator_qd": ("rad/s, m/s", "torso-emulator joint velocities"),
    "com_reference_vel": ("m/s", "the pattern's horizontal CoM velocity (x, y), heading frame"),
    "command": ("m/s, m/s, rad/s", "the velocity command: v_x, v_y (walking path frame), yaw rate"),
}

_ROLE = re.compile(r":(?:py:)?[a-z]+:`(~?)([^`<]+?)(?:\s*<[^>]+>)?`")
_NUMBER = r"-?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?"


# ----------------------------------------------------------------------------------------------------- names
def env_name(env_id: str) -> str:
    """``"biped_envs/AnklePrototype-v0"`` -> ``"AnklePrototype-v0"``."""
    return env_id.split("/")[-1]


def env_slug(env_id: str) -> str:
    """The card's file stem: ``"biped_envs/HOAP3Walk-v0"`` -> ``"hoap3-walk-v0"``."""
    name = env_name(env_id)
    name = re.sub(r"([a-z0-9])([A-Z])", r"\1-\2", name)
    name = re.sub(r"([A-Z]+)([A-Z][a-z])", r"\1-\2", name)
    return name.lower()


# ------------------------------------------------------------------------------------------ docstrings -> md
def rst_to_markdown(text: str) -> str:
    """A docstring's reST (roles, ``literal``, ``::`` blocks, ``===`` tables) as Markdown."""
    lines = textwrap.dedent(text).strip("\n").splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if re.fullmatch(r"=+( +=+)+\s*", line):   # a simple reST table: keep it verbatim
            block = [line]
            i += 1
            rules = 1
            while i < len(lines) and rules < 3:
                block.append(lines[i])
                rules += bool(re.fullmatch(r"=+( +=+)+\s*", lines[i]))
                i += 1
            out += ["```text", *block, "```"]
            continue
        if line.rstrip().endswith("::"):
            head = line.rstrip()[:-2].rstrip()
            if head:
                out.append(_inline(head) + ":")
            i += 1
            block: list[str] = []
            while i < len(lines) and (not lines[i].strip() or lines[i].startswith((" ", "\t"))):
                block.append(lines[i])
                i += 1
            while block and not block[-1].strip():
                block.pop()
            out += ["", "```text", *textwrap.dedent("\n".join(block)).strip("\n").splitlines(), "```", ""]
            continue
        out.append(_inline(line))
        i += 1
    return re.sub(r"\n{3,}", "\n\n", "\n".join(out)).strip() + "\n"


def _inline(line: str) -> str:
    line = _ROLE.sub(lambda m: f"`{m.group(2).strip().split('.')[-1] if m.group(1) else m.group(2).strip()}`", line)
    return re.sub(r"``([^`]+)``", r"`\1`", line)


def docstrings_of(task: Any) -> list[str]:
    """The module docstrings of the task's classes, most derived first (where term definitions are looked up)."""
    seen: list[str] = []
    for cls in type(task).__mro__:
        doc = inspect.getdoc(sys.modules[cls.__module__]) if cls.__module__.startswith("biped_envs") else None
        if doc and doc not in seen:
            seen.append(doc)
    return seen


def term_definition(docs: Sequence[str], name: str) -> str:
    """The parenthesis after the first ````name```` followed by `` (`` in ``docs``, or ``""``."""
    for doc in docs:
        for m in re.finditer(rf"``{re.escape(name)}`` \(", doc):
            depth, j = 1, m.end()
            while j < len(doc) and depth:
                depth += {"(": 1, ")": -1}.get(doc[j], 0)
                j += 1
            if not depth:
                return " ".join(_inline(doc[m.end():j - 1]).split())
    return ""


def docstring_paragraph(docs: Sequence[str], lead: str) -> str:
    """The first paragraph of ``docs`` starting with ``lead``, with the bullet list that follows it."""
    for doc in docs:
        paragraphs = re.split(r"\n\s*\n", doc)
        for k, para in enumerate(paragraphs):
            if para.lstrip().startswith(lead):
                found = [para]
                for nxt in paragraphs[k + 1:]:
                    if not nxt.lstrip().startswith("* "):
                        break
                    found.append(nxt)
                return rst_to_markdown("\n\n".join(found))
    return ""


# -------------------------------------------------------------------------------------------- config comments
def yaml_comments(path: Path) -> dict[str, str]:
    """``dotted.key -> comment`` of a YAML file's ``key: value  # comment`` lines (continuation comments joined)."""
    comments: dict[str, str] = {}
    stack: list[tuple[int, str]] = []
    last: str | None = None
    for raw in path.read_text().splitlines():
        stripped = raw.strip()
        if stripped.startswith("#"):
            if last is not None and raw.index("#") > 0:   # an indented continuation of the previous comment
                comments[last] = f"{comments.get(last, '')} {stripped.lstrip('#').strip()}".strip()
            continue
        m = re.match(r"^(\s*)([A-Za-z_][\w]*)\s*:(.*)$", raw)
        if not m:
            last = None
            continue
        indent, key, rest = len(m.group(1)), m.group(2), m.group(3)
        while stack and stack[-1][0] >= indent:
            stack.pop()
        dotted = ".".join([k for _, k in stack] + [key])
        stack.append((indent, key))
        last = None
        if "#" in rest:
            comments[dotted] = rest.split("#", 1)[1].strip()
            last = dotted
    return comments


# -------------------------------------------------------------------------------------------------- arguments
@dataclass(frozen=True)
class Argument:
    """One constructor kwarg of an env id, as the card's "Arguments" table shows it."""

    name: str
    default: str
    allowed: str
    requires: str = ""
    meaning: str = ""


def _message(exc: BaseException) -> str:
    return " ".join(str(exc).split())


def probe(build: Callable[..., Any], kwargs: Mapping[str, Any]) -> str | None:
    """The error message of ``build(**kwargs)``, or None where it builds (warnings silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            built = build(**kwargs)
        except Exception as exc:  # noqa: BLE001 - every validation error is a message to read
            return _message(exc)
    close = getattr(built, "close", None)
    if callable(close):
        close()
    return None


def task_kwarg_names(factory: Callable[..., Any]) -> list[str]:
    """The kwargs a task factory accepts, from its own unknown-argument error
    (:func:`biped_envs.validation.check_kwargs`)."""
    message = probe(factory, {"__card_probe__": 1}) or ""
    m = re.search(r"allowed: (.+)$", message)
    if not m:
        raise RuntimeError(f"the task factory did not list its kwargs: {message!r}")
    return [name.strip() for name in m.group(1).split(",")]


def _strip_subject(message: str, name: str) -> str:
    """The message without its ``owner:`` prefixes and its ``name=value`` subject."""
    message = re.sub(r"^(?:[\w./-]+: )+(?=\S*" + re.escape(name) + ")", "", message)
    return re.sub(rf"^{re.escape(name)}=\S+ ", "", message)


def _requirement(message: str) -> dict[str, Any]:
    """``{"torso": "emulator"}`` from "... only allowed with torso='emulator' (got ...)" / "needs torso='emulator'"."""
    m = re.search(r"(?:only allowed with|needs) (.+?)(?: \(got|;|$)", message)
    if not m:
        return {}
    return {k: ast.literal_eval(v) for k, v in re.findall(r"(\w+)=('[^']*'|\"[^\"]*\"|\w+)", m.group(1))
            if _literal(v)}


def _literal(text: str) -> bool:
    try:
        ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return False
    return True


def allowed_values(build: Callable[..., Any], name: str, context: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """(allowed values, requirements) of kwarg ``name`` from the validation messages of probe values."""
    ctx = dict(context)
    messages: list[str] = []
    for value in ("__card_probe__", -1e300, 1e300, -10**9):
        msg = probe(build, {**ctx, name: value})
        if msg is not None:
            messages.append(_strip_subject(msg, name))
    needs = next((r for r in map(_requirement, messages) if r), {})
    if needs and not ctx:
        inner, _ = allowed_values(build, name, needs)
        return inner, needs
    kind = ""
    for msg in messages:
        m = re.search(r"choose (.+)$", msg)
        if m:
            return m.group(1).rstrip("."), needs
        m = re.search(r"must be (?!finite|[<>]=?)(.+?)(?:, got \w+|;.*)?$", msg)
        if m and not kind:
            kind = m.group(1)
    bounds = []
    for msg in messages[1:]:
        m = re.search(rf"must be (>=|>|<=|<) ({_NUMBER})", msg)
        bound = m and f"{m.group(1).replace('>=', '≥').replace('<=', '≤')} {m.group(2)}"
        if bound and bound not in bounds and m.group(2) not in kind:   # "integer >= 1" states it already
            bounds.append(bound)
    extra = next((m.group(1) for m in (re.search(r"allowed: (.+)$", msg) for msg in messages) if m), "")
    if kind == "a real number" and not needs and probe(build, {**ctx, name: 0.0}) is not None:
        needs = _requirement(probe(build, {**ctx, name: 0.0}) or "")
    parts = [kind.removeprefix("a ").removeprefix("an ")] + bounds + ([extra] if extra else [])
    return "; ".join(p for p in parts if p), needs


def task_modules(task: Any) -> list[Any]:
    """The modules of the task's classes (most derived first) and the ``biped_envs.tasks`` helpers they import."""
    modules: list[Any] = []
    for cls in type(task).__mro__:
        if not cls.__module__.startswith("biped_envs"):
            continue
        module = sys.modules[cls.__module__]
        for mod in [module] + [sys.modules[getattr(v, "__module__", "")] for v in vars(module).values()
                               if getattr(v, "__module__", "").startswith("biped_envs.tasks")]:
            if mod not in modules:
                modules.append(mod)
    return modules


def kwarg_meaning(docs: Sequence[str], name: str) -> str:
    """What the task docstrings say of kwarg ``name``: the clause after ````name``:`` (a parenthesis between them
    skipped), else its parenthesis (:func:`term_definition`)."""
    for doc in docs:
        m = re.search(rf"``{re.escape(name)}``(?: \([^)]*\))?: (.+?)(?:\.\s|;|\n\s*\n|\n\*|$)", doc, re.S)
        if m:
            return " ".join(_inline(m.group(1)).split())
    return term_definition(docs, name)


def _pop_defaults(task: Any) -> dict[str, tuple[ast.expr, ast.AST, dict[str, Any]]]:
    """``name -> (default expression, enclosing function, module globals)`` of every ``kwargs.pop(name, default)``
    in the task's modules (its classes' and the task helpers they import), most derived first."""
    modules = task_modules(task)
    found: dict[str, tuple[ast.expr, ast.AST, dict[str, Any]]] = {}
    for module in modules:
        tree = ast.parse(inspect.getsource(module))
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                        and node.func.attr == "pop" and isinstance(node.func.value, ast.Name)
                        and node.func.value.id == "kwargs" and len(node.args) == 2
                        and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
                    found.setdefault(node.args[0].value, (node.args[1], func, vars(module)))
    return found


def _evaluate_default(task: Any, expr: ast.expr, func: ast.AST, namespace: dict[str, Any]) -> tuple[Any, str]:
    """(value, code) of a ``kwargs.pop`` default: a literal, or the expression (one local assignment followed)
    evaluated on the default-built task, with its code for the card."""
    try:
        return ast.literal_eval(expr), ""
    except ValueError:
        pass
    if isinstance(expr, ast.Name):
        for node in ast.walk(func):
            if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == expr.id for t in node.targets):
                expr = node.value
                break
    code = ast.unparse(expr)
    try:
        value = eval(code, dict(namespace), {"self": task, **vars(task)})  # noqa: S307 - this package's own source
    except Exception:  # noqa: BLE001
        return None, code
    return value, code


def _namespaces(task: Any) -> list[Any]:
    return [ns for ns in (getattr(task, "params", None), getattr(task, "settings", None),
                          getattr(task, "torso_options", None)) if ns is not None]


def resolved_value(task: Any, name: str) -> tuple[bool, Any, str]:
    """(found, value, where) of kwarg ``name`` in the default-built task's dataclasses: a field of the same name, a
    field of a settings section (``depth`` in ``squat``, ``push_impulse`` as ``push.impulse``) or a mapping entry
    (``arm_swing_deg`` as ``amplitudes_deg["arm_swing"]``)."""
    for ns in _namespaces(task):
        if not dataclasses.is_dataclass(ns):
            continue
        label = type(ns).__name__
        fields = {f.name for f in dataclasses.fields(ns)}
        if name in fields and not isinstance(getattr(ns, name), Mapping) \
                and not dataclasses.is_dataclass(getattr(ns, name)):
            return True, getattr(ns, name), label
        for f in sorted(fields):
            section = getattr(ns, f)
            if not dataclasses.is_dataclass(section):
                continue
            sub = {g.name for g in dataclasses.fields(section)}
            if name in sub:
                return True, getattr(section, name), f"{label}.{f}"
            if name.startswith(f + "_") and name[len(f) + 1:] in sub:
                return True, getattr(section, name[len(f) + 1:]), f"{label}.{f}"
        for f in sorted(fields):
            value = getattr(ns, f)
            if isinstance(value, Mapping) and not f.startswith("reward"):
                for key in value:
                    if name.startswith(f"{key}_"):
                        return True, value[key], f"{label}.{f}"
    return False, None, ""


def field_comments(cls: type) -> dict[str, str]:
    """``field -> comment`` of a dataclass's ``name: type = default  # comment`` source lines."""
    try:
        source = inspect.getsource(cls)
    except (OSError, TypeError):
        return {}
    return {m.group(1): m.group(2).strip() for m in re.finditer(r"^\s+(\w+):[^=\n]+=[^#\n]+#(.*)$", source, re.M)}


def fmt(value: Any) -> str:
    """A default value as the card shows it (floats to 6 significant digits, sequences as lists)."""
    if isinstance(value, (bool, np.bool_)) or value is None:
        return repr(bool(value) if isinstance(value, np.bool_) else value)
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (tuple, list, np.ndarray)):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {fmt(v)}" for k, v in value.items()) + "}"
    return repr(value)


def task_arguments(env_id: str, task: Any, comments: Mapping[str, str]) -> list[Argument]:
    """Every task kwarg of ``env_id`` with its default, allowed values, requirements and meaning."""
    factory = load_factory(ENV_IDS[env_id][0])
    pops = _pop_defaults(task)
    meanings: dict[str, str] = {}
    for ns in _namespaces(task):
        if dataclasses.is_dataclass(ns):
            meanings.update(field_comments(type(ns)))
    meanings.update({k: v for k, v in comments.items() if "." not in k})
    docs = [d for d in (inspect.getdoc(m) for m in task_modules(task)) if d]
    rows = []
    for name in task_kwarg_names(factory):
        allowed, needs = allowed_values(factory, name, {})
        found, value, _ = resolved_value(task, name)
        code = ""
        if name == "episode_seconds":   # the truncation, whatever decides it (config, plan duration)
            value, found = round(task.max_steps * task.dt, 9), True
        elif not found and needs:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                context_task = factory(**needs)
            found, value, _ = resolved_value(context_task, name)
            context_task.close()
        if not found and name in pops:
            value, code = _evaluate_default(task, *pops[name])
            found = True
        default = f"`{fmt(value)}`" if found else "—"
        if code:
            default += f" (computed: `{code}`)"
        requires = ", ".join(f"{k}={v!r}" for k, v in needs.items())
        rows.append(Argument(name, default, allowed, requires, meanings.get(name) or kwarg_meaning(docs, name)))
    return rows


def env_arguments(env_id: str) -> list[Argument]:
    """The kwargs every id takes (:class:`biped_envs.env.BipedEnv`, :func:`biped_envs.factory.make_env`)."""
    from .env import BipedEnv

    factory_path = ENV_IDS[env_id][0]
    build = lambda **kw: make_env(factory_path, **kw)  # noqa: E731
    rows = []
    params = list(inspect.signature(make_env).parameters.values())[1:] + \
        list(inspect.signature(BipedEnv.__init__).parameters.values())[2:]
    for p in params:
        if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        allowed, _ = allowed_values(build, p.name, {})
        if not allowed:
            allowed = str(p.annotation).replace("'", "")
        rows.append(Argument(p.name, f"`{fmt(p.default)}`", allowed))
    return rows


# ---------------------------------------------------------------------------------------------------- facts
def _actuator_kind(model: Any, i: int) -> tuple[str, str]:
    """(kind, what ctrl = +-1 means) of actuator ``i`` (:mod:`biped_envs.robots.actuation`)."""
    import mujoco

    if int(model.actuator_biastype[i]) == int(mujoco.mjtBias.mjBIAS_NONE):
        return "torque motor", f"±{model.actuator_gear[i, 0]:.4g} N·m"
    kp = -float(model.actuator_biasprm[i, 1])
    if kp <= 0.0:
        return "servo", "—"
    half, mid = float(model.actuator_gainprm[i, 0]) / kp, float(model.actuator_biasprm[i, 0]) / kp
    slide = int(model.jnt_type[model.actuator_trnid[i, 0]]) == int(mujoco.mjtJoint.mjJNT_SLIDE)
    if slide:
        return "position servo", f"target {mid - half:.4g} … {mid + half:.4g} m"
    return "position servo", f"target {math.degrees(mid - half):.1f}° … {math.degrees(mid + half):.1f}°"


def action_rows(task: Any) -> list[tuple[str, ...]]:
    """(index, actuator, joint, kind, ctrl = +-1, nominal action) per action component."""
    model = task.model
    n = int(task.action_space.shape[0])
    names = list(getattr(task, "action_names", None) or [model.actuator(i).name for i in range(n)])
    nominal = np.asarray(task.nominal_action, dtype=float)
    rows = []
    for k, name in enumerate(names):
        i = model.actuator(name).id
        joint = model.joint(int(model.actuator_trnid[i, 0])).name
        kind, meaning = _actuator_kind(model, i)
        rows.append((str(k), f"`{name}`", f"`{joint}`", kind, meaning, f"{nominal[k]:.3f}"))
    return rows


def block_elements(task: Any, block: str, size: int) -> str:
    """The element names of an observation block where the task names them (its joints)."""
    joints = list(getattr(task, "joints", None) or task.spec.joints)
    if block in ("q", "qd", "r", "rd", "rdd") and size == len(joints):
        return ", ".join(joints)
    return ""


def observation_rows(task: Any) -> list[tuple[str, ...]]:
    """(block, slice, size, units, meaning, elements) per ``obs_layout`` block."""
    rows = []
    for block, sl in task.obs_layout.items():
        units, meaning = BLOCK_MEANINGS.get(block, ("?", "(undocumented: add it to biped_envs.cards.BLOCK_MEANINGS)"))
        size = sl.stop - sl.start
        rows.append((f"`{block}`", f"{sl.start}:{sl.stop}", str(size), units, _inline(meaning),
                     block_elements(task, block, size)))
    return rows


def undocumented_blocks() -> dict[str, list[str]]:
    """Observation blocks of the registered ids (default kwargs) without a :data:`BLOCK_MEANINGS` entry."""
    missing = {}
    for env_id in ENV_IDS:
        task = _default_task(env_id)
        gaps = [b for b in task.obs_layout if b not in BLOCK_MEANINGS]
        task.close()
        if gaps:
            missing[env_id] = gaps
    return missing


def reward_rows(task: Any, comments: Mapping[str, str]) -> list[tuple[str, ...]]:
    """(term, weight, scale, definition, config comment) per reward term, in the config's order."""
    settings = task.settings
    weights = dict(settings.reward_weights)
    scales = dict(getattr(settings, "reward_scales", {}) or {})
    docs = docstrings_of(task)
    rows = []
    for term, weight in weights.items():
        scale = ", ".join(f"{k} = {fmt(v)}" for k, v in scales.items() if k == term or k.startswith(term + "_"))
        rows.append((f"`{term}`", fmt(weight), scale, term_definition(docs, term),
                     _inline(comments.get(f"reward_weights.{term}", ""))))
    return rows


def reset_spread(env_id: str, task: Any) -> list[tuple[str, str, str]]:
    """(joint, nominal angle, max deviation over :data:`RESET_SAMPLES` seeded resets) in degrees."""
    joints = list(getattr(task, "joints", None) or task.spec.joints)
    model = task.model
    adr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
    state = task.new_state(1)
    nominal = getattr(task, "start_qpos", getattr(task, "standing_qpos", model.qpos0))[adr]
    q = []
    for seed in range(RESET_SAMPLES):
        state.rng[0] = np.random.default_rng(seed)
        qpos, _ = task.reset_row(0, state)
        q.append(qpos[adr])
    dev = np.abs(np.array(q) - nominal).max(axis=0)
    deg = lambda x: f"{math.degrees(x):.2f}".replace("-0.00", "0.00")  # noqa: E731
    return [(f"`{j}`", deg(n), deg(d)) for j, n, d in zip(joints, nominal, dev)]


def settings_rows(task: Any, comments: Mapping[str, str], pattern: str) -> list[tuple[str, str, str]]:
    """(setting, value, config comment) of the top-level settings whose names match ``pattern``."""
    settings = task.settings
    return [(f"`{f.name}`", fmt(getattr(settings, f.name)), _inline(comments.get(f.name, "")))
            for f in dataclasses.fields(settings) if re.search(pattern, f.name)]


def info_rows(env_id: str) -> list[tuple[str, str, str]]:
    """(key, dtype, shape) of the info of one nominal step of the default env (seed 0)."""
    env = gym.make(env_id)
    try:
        env.reset(seed=0)
        task = env.unwrapped.task
        info = env.step(np.asarray(task.nominal_action, dtype=np.float32))[4]
    finally:
        env.close()
    rows = []
    for key, value in info.items():
        arr = np.asarray(value)
        kind = "bool" if arr.dtype == bool else ("int" if arr.dtype.kind in "iu" else "float")
        rows.append((f"`{key}`", kind, str(tuple(arr.shape)) if arr.shape else "scalar"))
    return rows


def _default_task(env_id: str) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_factory(ENV_IDS[env_id][0])()


def _config_file(task: Any, args: Sequence[Argument]) -> str:
    default = next((a.default for a in args if a.name == "config"), "")
    m = re.match(r"`'([^']+)'`", default)
    return m.group(1) if m else ""


# ------------------------------------------------------------------------------------------------- markdown
def table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A Markdown table (``|`` in cells escaped)."""
    esc = lambda s: str(s).replace("|", "\\|").replace("\n", " ")  # noqa: E731
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def baseline_command(env_id: str, out_json: str = "out.json") -> str:
    """The ``biped eval`` command that produces a card's baseline numbers."""
    return (f"biped eval --env {env_id} --policy {BASELINE_POLICIES[env_id]} --episodes {BASELINE_EPISODES} "
            f"--seed {BASELINE_SEED} --quiet --json {out_json}")


def baseline_section(env_id: str, baselines: Mapping[str, Any]) -> str:
    """The card's "Classical baseline" section from ``baselines.json``'s entry for ``env_id``."""
    entry = baselines.get(env_id)
    regenerate = "python -m biped_envs.cards --out docs/envs --baselines"
    if env_id not in BASELINE_POLICIES:
        return "No classical controller is registered as this env's baseline (`BASELINE_POLICIES`).\n"
    if entry is None:
        return f"No numbers recorded yet: run `{regenerate}`.\n"
    metrics = entry["metrics"]
    rows = []
    for key, value in metrics.items():
        if key.endswith("_ci95"):
            continue
        text = fmt(value)
        if f"{key}_ci95" in metrics:
            lo, hi = metrics[f"{key}_ci95"]
            text += f" [{lo:.2f}, {hi:.2f}]"
        rows.append((f"`{key}`", text))
    episodes = entry.get("per_episode", [])
    keys = [k for k in (episodes[0] if episodes else {}) if k != "seed"]
    per = [[str(e["seed"])] + [fmt(e[k]) for k in keys] for e in episodes]
    versions = ", ".join(f"{k} {v}" for k, v in entry.get("versions", {}).items())
    return (f"`{entry['policy']}` on the default env, {entry['episodes']} episodes, episode i from "
            f"`reset(seed={entry['seed']} + i)` (fall rate with its 95 % Wilson interval):\n\n"
            f"```bash\n{entry['command']}\n```\n\n" + table(("metric", "value"), rows) + "\n"
            + table(["seed"] + keys, per) + f"\nMeasured with {versions}. Regenerate: `{regenerate}`.\n")


def env_card(env_id: str, baselines: Mapping[str, Any], image_dir: str = "../images/envs") -> str:
    """The Markdown card of ``env_id`` (everything but the render and the baselines computed now)."""
    env = gym.make(env_id)
    task = env.unwrapped.task
    try:
        return _card(env_id, env, task, baselines, image_dir)
    finally:
        env.close()


def _card(env_id: str, env: Any, task: Any, baselines: Mapping[str, Any], image_dir: str) -> str:
    name, slug, summary = env_name(env_id), env_slug(env_id), ENV_IDS[env_id][1]
    docs = docstrings_of(task)
    comment_table: dict[str, str] = {}
    args = task_arguments(env_id, task, {})
    config = _config_file(task, args)
    if config:
        comment_table = yaml_comments(config_path(config))
        args = [dataclasses.replace(a, meaning=a.meaning or _inline(comment_table.get(a.name, ""))) for a in args]
    obs_space, act_space = env.observation_space, env.action_space
    controls_doc = inspect.getdoc(type(task).controls) or ""
    model = task.model
    keyframes = [model.key(i).name for i in range(model.nkey)]
    s = []
    s.append(f"# {name}\n\n<!-- generated by `python -m biped_envs.cards --out docs/envs`: do not edit -->\n\n"
             f"![{name}]({image_dir}/{slug}.png)\n\n{summary}.\n")
    s.append(table(("", "value"), [
        ("id", f"`{env_id}`"),
        ("make", f"`gym.make(\"{env_id}\")`, `gym.make_vec(\"{env_id}\", num_envs=N)` (native vector env)"),
        ("action space", f"`{act_space}`"),
        ("observation space", f"`Box(-inf, inf, {obs_space.shape}, {obs_space.dtype})`"),
        ("control period", f"{task.dt:g} s ({task.frame_skip} physics steps of {model.opt.timestep:g} s)"),
        ("task", f"`{type(task).__module__}.{type(task).__name__}`"),
        ("config", f"`configs/{config}`" if config else "—"),
    ]))
    s.append("## Description\n\n" + rst_to_markdown(docs[0]) if docs else "## Description\n\n—\n")
    s.append("## Action space\n\n"
             f"`{act_space}`: one normalized command per driven actuator, clipped to [-1, 1] (a non-finite "
             "action raises). How the action becomes MuJoCo's `ctrl` (`" + type(task).__name__ + ".controls`):\n\n"
             + "> " + rst_to_markdown(controls_doc).strip().replace("\n", "\n> ") + "\n\n"
             "Components (the actuator's `ctrl` = ±1 is its torque limit for a motor, the ends of its target range "
             "for a servo; the nominal action holds the start pose):\n\n"
             + table(("#", "actuator", "joint", "kind", "ctrl = ±1", "nominal action"), action_rows(task)))
    s.append("## Observation space\n\n"
             f"`{obs_space}`, named blocks in `env.unwrapped.obs_layout` (block -> slice; "
             "`obs[..., layout[\"com\"]]`). The default kwargs' layout:\n\n"
             + table(("block", "slice", "size", "units", "meaning", "elements"), observation_rows(task)))
    s.append("## Rewards\n\n"
             "reward = Σ weight × term (`biped_envs.rewards.compose`: the weights carry the signs; each weighted "
             f"term is reported as `info[\"reward/<term>\"]`). Weights and scales of `configs/{config}`:\n\n"
             + table(("term", "weight", "scale", "definition", "config comment"), reward_rows(task, comment_table)))
    reset_doc = inspect.getdoc(type(task).reset_row) or ""
    s.append("## Starting state\n\n"
             + f"`{type(task).__name__}.reset_row`: {_inline(' '.join(reset_doc.split()))}\n\n"
             + table(("setting", "value", "config comment"),
                     settings_rows(task, comment_table, r"reset|^(?!fall).*tilt")) + "\n"
             + f"Model keyframes: {', '.join(f'`{k}`' for k in keyframes) or 'none'}. Joint angles (deg) at "
             f"reset over seeds 0–{RESET_SAMPLES - 1} (default kwargs): nominal and the largest deviation from it.\n\n"
             + table(("joint", "nominal (deg)", "max deviation (deg)"), reset_spread(env_id, task)))
    termination = docstring_paragraph(docs, "Termination")
    flags = [r for r in info_rows(env_id) if r[1] == "bool"]
    s.append("## Episode end\n\n"
             "**Termination**\n\n"
             + (termination or "The task's `evaluate` sets `terminated` from the thresholds below.\n")
             + "\nThresholds in the settings:\n\n"
             + table(("setting", "value", "config comment"), settings_rows(task, comment_table, r"fall|tip")) + "\n"
             "Diverging physics (a non-finite state or sensor, MuJoCo's own reset after a bad acceleration, a joint "
             "speed above `biped_envs.core.MAX_JOINT_SPEED`) also terminates, with `info[\"physics_error\"]`.\n\n"
             f"**Truncation** after `max_steps` = {task.max_steps} control steps = {task.max_steps * task.dt:g} s "
             "(`episode_seconds`).\n\nBoolean `info` flags of the default env:\n\n"
             + table(("key", "dtype", "shape"), flags)
             + "\n<details><summary>All info keys of a step</summary>\n\n"
             + table(("key", "dtype", "shape"), info_rows(env_id)) + "\n</details>\n")
    s.append("## Arguments\n\n"
             f"`gym.make(\"{env_id}\", **kwargs)`; every kwarg is validated at construction (an unknown name or a "
             "bad value raises, naming what is allowed). Defaults are the default env's values (its config file "
             "included; \"computed\" shows the code that decides a default; a kwarg with requirements: its default "
             "where they hold). Allowed values are the validation's "
             "own words.\n\n"
             + table(("kwarg", "default", "allowed", "requires", "meaning"),
                     [(f"`{a.name}`", a.default, a.allowed, a.requires, a.meaning) for a in args])
             + "\nRendering and randomization (every id):\n\n"
             + table(("kwarg", "default", "allowed"), [(f"`{a.name}`", a.default, a.allowed)
                                                       for a in env_arguments(env_id)]))
    s.append("## Classical baseline\n\n" + baseline_section(env_id, baselines))
    s.append("## Version history\n\n* v0: initial version.\n")
    return "\n".join(part.rstrip() + "\n" for part in s)


def index_page(env_ids: Sequence[str], baselines: Mapping[str, Any]) -> str:
    """The cards' index: one row per id with its spaces and baseline."""
    rows = []
    for env_id in env_ids:
        env = gym.make(env_id)
        act, obs = env.action_space.shape, env.observation_space.shape
        env.close()
        entry = baselines.get(env_id)
        base = f"`{entry['policy']}`: return {entry['metrics']['return_mean']:.1f}" if entry else "—"
        rows.append((f"[{env_name(env_id)}]({env_slug(env_id)}.md)", ENV_IDS[env_id][1], str(act), str(obs), base))
    return ("# Environments\n\n<!-- generated by `python -m biped_envs.cards --out docs/envs`: do not edit -->\n\n"
            "One card per registered id (`biped_envs.ENV_IDS`), generated from the code: spaces, observation layout, "
            "rewards, starting state, episode end, arguments, a render and the classical baseline.\n\n"
            + table(("env", "description", "action", "observation", "baseline (default env)"), rows)
            + "\nRegenerate: `python -m biped_envs.cards --out docs/envs` (`--renders` for the stills, "
            "`--baselines` to rerun the baselines).\n")


# ----------------------------------------------------------------------------------------------- slow parts
def render_still(env_id: str, path: Path, width: int = 640, height: int = 480) -> None:
    """A PNG of the default env after :data:`RENDER_STEPS` nominal steps (seed 0), overlay on."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image

    env = gym.make(env_id, render_mode="rgb_array", width=width, height=height, render_overlay=True)
    try:
        env.reset(seed=0)
        nominal = np.asarray(env.unwrapped.task.nominal_action, dtype=np.float32)
        for _ in range(RENDER_STEPS):
            env.step(nominal)
        frame = env.render()
    finally:
        env.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    matplotlib.image.imsave(path, frame)


def biped_executable() -> str:
    """The ``biped`` console script of this interpreter's environment (else the one on PATH)."""
    local = Path(sys.executable).with_name("biped")
    found = str(local) if local.exists() else shutil.which("biped")
    if not found:
        raise RuntimeError("the `biped` command is not installed (pip install -e .)")
    return found


def run_baseline(env_id: str, workdir: Path) -> dict[str, Any]:
    """Run :func:`baseline_command` for ``env_id``; its JSON with the command added."""
    out = workdir / f"{env_slug(env_id)}.json"
    command = baseline_command(env_id, str(out)).split()
    subprocess.run([biped_executable(), *command[1:]], check=True)
    result = json.loads(out.read_text())
    result["command"] = baseline_command(env_id)
    return result


# --------------------------------------------------------------------------------------------------- driver
def load_baselines(out: Path) -> dict[str, Any]:
    path = out / BASELINES_FILE
    return json.loads(path.read_text()) if path.is_file() else {}


def generate(out: Path, env_ids: Sequence[str] | None = None, renders: Path | None = None,
             baselines: bool = False) -> list[Path]:
    """Write the cards of ``env_ids`` (default: all) and the index into ``out``; with ``renders`` the stills into
    that folder, with ``baselines`` rerun the baselines into ``out/baselines.json`` first. Returns the paths written."""
    env_ids = list(env_ids or ENV_IDS)
    out.mkdir(parents=True, exist_ok=True)
    data = load_baselines(out)
    written: list[Path] = []
    if baselines:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            for env_id in env_ids:
                if env_id in BASELINE_POLICIES:
                    data[env_id] = run_baseline(env_id, Path(tmp))
        path = out / BASELINES_FILE
        path.write_text(json.dumps(dict(sorted(data.items())), indent=2) + "\n")
        written.append(path)
    if renders is not None:
        for env_id in env_ids:
            path = renders / f"{env_slug(env_id)}.png"
            render_still(env_id, path)
            written.append(path)
    for env_id in env_ids:
        path = out / f"{env_slug(env_id)}.md"
        path.write_text(env_card(env_id, data))
        written.append(path)
    path = out / "index.md"
    path.write_text(index_page(list(ENV_IDS), data))
    written.append(path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m biped_envs.cards", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/envs"), help="folder of the cards")
    parser.add_argument("--env", action="append", help="only this id (repeatable; the index lists every id)")
    parser.add_argument("--renders", action="store_true", help="also render a still per id")
    parser.add_argument("--images", type=Path, default=None,
                        help="folder of the stills (default: OUT/../images/envs)")
    parser.add_argument("--baselines", action="store_true", help="rerun the classical baselines (biped eval)")
    args = parser.parse_args(argv)
    images = args.images or args.out.parent / "images" / "envs"
    for path in generate(args.out, args.env, images if args.renders else None, args.baselines):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
