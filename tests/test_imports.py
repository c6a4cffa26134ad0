"""The import structure of ``biped_envs`` and ``agents``: no import cycle, and no layer importing a higher one.

Every module of both packages (and ``biped_envs.configs``, installed from ``configs/``) is parsed with ``ast``,
nothing is imported.  Every import statement counts: at module level, inside functions and classes, under
``if TYPE_CHECKING``.  ``import a.b`` depends on the module ``a.b``; ``from a import b`` on ``a.b`` when that is a
module of the scan, else on ``a`` (the name comes from its ``__init__``); relative imports are resolved against the
importing module's package.  An import of ``biped_envs`` or ``agents`` that names no module of the scan fails
(a broken import).

Layers, lowest first (:data:`LAYERS`); a module may import its own layer and the ones below:

* ``biped_envs``: foundation (validation, configuration, physics and math kernels, simulation, references,
  rewards, randomization, pushes) < gait (footstep plans and patterns: robot-agnostic) < robots (models, their
  specs, kinematics) < tasks < envs (the env core, Gymnasium and vector envs, rendering, the factory and the
  registration).  So ``biped_envs.pushes`` imports nothing from ``biped_envs.tasks``.
* ``agents``, above all of ``biped_envs`` (which never imports ``agents``): the policy protocol < the controllers
  and the scoring of a policy (``agents.evaluate``; the RL training's periodic evaluation uses it) < the RL library
  < any policy by name (``agents.registry``: controllers, runs, shipped agents) < experiments < the command line.
  The first four are the policies; so policies < experiments < cli.  The docs generators sit with what they
  document: the model cards (``agents.cards``) with the experiments, the CLI reference with the command line.

A module belongs to the layer of the longest entry naming it or a package above it, so a new module of a package
joins its package's layer.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
#: package -> its folder (``biped_envs.configs`` is installed from the top-level ``configs/``)
SOURCES = {"biped_envs": ROOT / "biped_envs", "biped_envs.configs": ROOT / "configs", "agents": ROOT / "agents"}
SCANNED = ("biped_envs", "agents")

#: (layer, the modules and packages in it), lowest first
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("biped_envs foundation", ("biped_envs.validation", "biped_envs.config", "biped_envs.configs",
                               "biped_envs.assets", "biped_envs.physics", "biped_envs.kernels", "biped_envs.sim",
                               "biped_envs.references", "biped_envs.rewards", "biped_envs.linearize",
                               "biped_envs.torso_wrench", "biped_envs.randomization", "biped_envs.pushes",
                               "biped_envs.stepping", "biped_envs.commands")),
    ("biped_envs gait", ("biped_envs.gait",)),
    ("biped_envs robots", ("biped_envs.robots",)),
    ("biped_envs tasks", ("biped_envs.tasks",)),
    ("biped_envs envs", ("biped_envs",)),
    ("agents policy protocol", ("agents", "agents.policy", "agents.provenance")),
    ("agents controllers and evaluation", ("agents.controllers", "agents.evaluate")),
    ("agents rl", ("agents.rl",)),
    ("agents policy registry", ("agents.registry",)),
    ("agents experiments", ("agents.experiments", "agents.cards")),
    ("agents cli", ("agents.cli", "agents.cli_reference")),
)

@dataclass(frozen=True)
class Import:
    source: str
    target: str
    where: str  # path:line of the statement

    def __str__(self) -> str:
        return f"{self.source} -> {self.target} ({self.where})"


def _modules() -> dict[str, Path]:
    """Module name -> file, for every module of :data:`SOURCES` (a package is its ``__init__.py``)."""
    out: dict[str, Path] = {}
    for package, folder in SOURCES.items():
        for path in sorted(folder.rglob("*.py")):
            parts = path.relative_to(folder).with_suffix("").parts
            if "__pycache__" in parts:
                continue
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join((package, *parts))] = path
    return out


def _scanned(name: str) -> bool:
    return any(name == root or name.startswith(root + ".") for root in SCANNED)


def _imports(modules: dict[str, Path]) -> list[Import]:
    """Every import of a scanned package by a scanned module (module docstring)."""
    out: list[Import] = []
    for module, path in modules.items():
        package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
        where = str(path.relative_to(ROOT))
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = package[:len(package) - node.level + 1]
                    base = ".".join(parts + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                           for alias in node.names]
            else:
                continue
            out += [Import(module, t, f"{where}:{node.lineno}") for t in targets if _scanned(t)]
    return out


MODULES = _modules()
IMPORTS = _imports(MODULES)


def _layer(module: str) -> int:
    best, rank = -1, None
    for i, (_, names) in enumerate(LAYERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, rank = len(name), i
    assert rank is not None, f"{module} is in no layer: add it to LAYERS"
    return rank


def _checked() -> list[Import]:
    return [i for i in IMPORTS if i.source != i.target]


def _cycles(imports: list[Import]) -> list[list[Import]]:
    """One cycle through every strongly connected component of more than one module (Tarjan), as its imports."""
    graph: dict[str, dict[str, Import]] = defaultdict(dict)
    for i in imports:
        graph[i.source].setdefault(i.target, i)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []

    def visit(v: str) -> None:  # recursive: the import graph is shallow
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    return [_cycle_through(min(component), component, graph) for component in components]


def _cycle_through(start: str, component: set[str], graph: dict[str, dict[str, Import]]) -> list[Import]:
    """The shortest cycle from ``start`` back to it inside ``component`` (breadth first), as its imports."""
    into: dict[str, Import | None] = {start: None}  # module -> the import that reached it
    queue = [start]
    for v in queue:
        for w, imp in sorted(graph[v].items()):
            if w == start:
                path = [imp]
                while (back := into[path[0].source]) is not None:
                    path.insert(0, back)
                return path
            if w in component and w not in into:
                into[w] = imp
                queue.append(w)
    raise AssertionError(f"no cycle through {start}")  # a strongly connected component always has one


def test_the_scan_sees_every_module_and_import() -> None:
    """Both packages are found, with imports at function level and relative imports resolved; every import of a
    scanned package names a module of the scan."""
    assert {"biped_envs", "biped_envs.robots.leg_ik", "agents.cli", "agents.rl.train"} <= set(MODULES)
    found = {(i.source, i.target) for i in IMPORTS}
    assert ("agents.rl.train", "agents.evaluate") in found  # from ..evaluate import evaluate
    assert ("biped_envs.robots.hoap3", "biped_envs.robots.leg_ik") in found
    assert ("agents.cli.app", "agents.experiments.reproduce") in found  # inside a function
    unknown = [str(i) for i in IMPORTS if i.target not in MODULES]
    assert not unknown, "imports of modules that do not exist:\n" + "\n".join(unknown)


def test_no_import_cycles() -> None:
    cycles = _cycles(_checked())
    text = ["  " + " -> ".join([c[0].source] + [i.target for i in c]) + "\n" + "\n".join(
        f"      {i}" for i in c) for c in cycles]
    assert not cycles, f"{len(cycles)} import cycle(s):\n" + "\n".join(text)


def test_biped_envs_never_imports_agents() -> None:
    bad = [str(i) for i in IMPORTS if i.source.split(".")[0] == "biped_envs" and i.target.split(".")[0] == "agents"]
    assert not bad, "biped_envs imports agents:\n" + "\n".join(bad)


def test_no_layer_imports_a_higher_one() -> None:
    bad = [f"{i}: {LAYERS[_layer(i.source)][0]} imports {LAYERS[_layer(i.target)][0]}"
           for i in _checked() if _layer(i.target) > _layer(i.source)]
    assert not bad, "imports of a higher layer:\n" + "\n".join(bad)


def test_pushes_imports_nothing_from_tasks() -> None:
    """The pushes are a lower layer of the tasks (foundation < tasks), stated on its own."""
    bad = [str(i) for i in IMPORTS if i.source == "biped_envs.pushes" and i.target.startswith("biped_envs.tasks")]
    assert not bad, "biped_envs.pushes imports biped_envs.tasks:\n" + "\n".join(bad)


def test_registered_controllers_sit_at_or_below_the_registry() -> None:
    """The controllers' table names its classes as strings ("module:Class", imported on demand): each is a module
    of the scan in a layer the registry may import."""
    from agents.controllers.registry import CONTROLLERS

    for name, (path, _) in CONTROLLERS.items():
        module = path.partition(":")[0]
        assert module in MODULES, (name, module)
        assert _layer(module) <= _layer("agents.controllers.registry"), (name, module)
