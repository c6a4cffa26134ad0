"""The README's and the docs' commands run as written.

``test_docs_commands`` (slow tier) extracts every ```bash block of ``README.md`` and ``docs/**/*.md`` and every
```python block, and runs them: each page's blocks in document order, in a temporary directory of its own
(``configs`` linked in, so that ``configs/sweeps/...`` resolves as at the repository root; ``TMPDIR`` points
there too). Output paths must be relative, so that outputs land in that directory: a command with an absolute
output path fails without running. Two test items: ``hand-written`` (the README and the pages written by hand)
and ``generated`` (the generated ``docs/envs``, ``docs/agents``, ``docs/api`` and ``docs/cli.md``, which count only
where they hold bash or python blocks). Pages run two at a time. Placeholders (``ID``, ``PATH``, ``{ppo,sac}``)
belong in ```text blocks; ``test_bash_blocks_have_no_placeholders`` (default tier) checks that none is left in a
bash block.

So that the whole test takes about 3 minutes, it runs some commands with a smaller budget than written:

* ``pip install ...`` lines are skipped (the test runs inside an installed environment; installing would change
  it), and with them the ``&& mkdocs serve`` of the docs line (a server that does not exit);
* ``python -m pytest`` without test paths (the whole default tier, 2.5-3 min by itself) gets ``--collect-only``;
  with test paths it runs as written, at the repository root;
* ``biped train``: ``--timesteps`` is set (or added) to 4096 for a new run and to 8192 for a ``--resume`` (one or
  two PPO rollouts; the resumed run continues past the first one's step count), with no evaluation, no
  checkpoints and, for a new run, ``n_epochs=1`` (``--set``, put before the command's own ``--set`` values);
* ``biped sweep FILE``: FILE is replaced by a copy with 2 policies, 1 seed, 1 episode of at most 1 s, and the first
  value of each grid key (or 1 random sample); ``--backend ray`` is skipped where Ray is not installed;
* ``biped eval`` / ``compare``: ``--episodes`` 1 (``--num-envs`` at most that); ``compare`` loses ``--push-sweep``
  and ``--trials`` (a push sweep of an SB3 agent takes 20-40 s even with one trial; ``biped push-sweep`` commands
  run, with ``--trials 1``, on a walking env with ``--tol 8``); ``biped fall-rate``: ``--episodes 1``,
  ``--num-envs 1`` and its first impulse only; ``biped bench`` gets ``--steps 20`` (unless it sets ``--steps``) and
  N = 1, 4;
* a command or snippet that two pages share runs once (unless it reads what an earlier command of its page wrote:
  ``--resume``, ``sb3:``, ``runs/``);
* ``biped reproduce`` of an experiment in :data:`DEFERRED` (each 13-77 s on a 2-core machine) is checked without
  running: the experiment is listed by ``biped list`` and every option of the command is in
  ``biped reproduce --help``. The reports under ``docs/results/`` are those commands' output, and the slow tier's
  ``reproduce`` tests run the experiments in full. ``BIPED_DOCS_FULL=1`` runs everything as written instead (all
  reductions off).
"""

from __future__ import annotations

import concurrent.futures
import importlib.util
import os
import re
import shlex
import subprocess
import sys
import shutil
import tempfile
import time
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
FULL = os.environ.get("BIPED_DOCS_FULL", "") == "1"

#: reproduce experiments too long for this test's budget (wall time measured on the 2-core VM)
DEFERRED = {
    "thesis-dip": "27 s",
    "thesis-teo-squat": "13-25 s",
    "thesis-hoap3-walk": "17-77 s",
    "paper-torso": "36-47 s per robot",
}

#: the pages written by hand (their links are checked); the other docs pages are generated or owned elsewhere
HAND_WRITTEN = ("README.md", "docs/index.md", "docs/getting-started.md", "docs/architecture.md", "docs/concepts.md",
                "docs/metrics.md", "docs/controllers.md", "docs/rl.md", "docs/randomization.md", "docs/sweeps.md",
                "docs/benchmarks.md", "docs/faq.md", "docs/results/index.md", "docs/results/agents.md",
                "docs/results/dip-free-foot.md", "docs/results/push-recovery.md", "docs/results/teo-walk.md",
                "docs/results/robustness.md", "docs/results/gait-checks.md", "docs/results/models.md",
                "docs/results/paper-torso.md")

FENCE = re.compile(r"^```([\w+-]*)[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
PLACEHOLDER = re.compile(r"^(?:[A-Z][A-Z0-9_]*(?::[A-Z]+)?|K=V|KEY=VALUE|\.\.\.|…)$")


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def blocks(path: Path) -> list[tuple[str, str]]:
    """(language, body) of every fenced block of ``path``, in document order."""
    return [(m.group(1).lower(), m.group(2)) for m in FENCE.finditer(path.read_text(encoding="utf-8"))]


def bash_commands(body: str) -> list[str]:
    """The logical lines of a bash block: continuations joined, blank and comment-only lines dropped."""
    out, current = [], ""
    for line in body.splitlines():
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        current += line
        if current.strip() and not current.strip().startswith("#"):
            out.append(current.strip())
        current = ""
    if current.strip():
        out.append(current.strip())
    return out


def tokens(command: str) -> list[str]:
    return shlex.split(command, comments=True)


# ---------------------------------------------------------------------------------------------------------------
# default tier: the blocks' form


def test_bash_blocks_have_no_placeholders() -> None:
    """Placeholders (ID, PATH, N, {a,b}, a|b, [--opt ...]) go in ```text blocks; bash blocks must run as written."""
    bad = []
    for path in doc_files():
        for lang, body in blocks(path):
            if lang not in ("bash", "sh", "shell", "console"):
                continue
            assert lang == "bash", f"{path.relative_to(ROOT)}: use ```bash (or ```text for usage lines), not ```{lang}"
            for command in bash_commands(body):
                for tok in tokens(command):
                    value = tok.split("=", 1)[1] if tok.startswith("--") and "=" in tok else tok
                    if (PLACEHOLDER.match(value) or re.fullmatch(r"\{[\w.-]+(,[\w.-]+)+\}", value)
                            or re.fullmatch(r"[\w.-]+(\|[\w.-]+)+", value) or value.startswith("[-")):
                        bad.append(f"{path.relative_to(ROOT)}: {value!r} in: {command}")
    assert not bad, "placeholders in bash blocks:\n" + "\n".join(bad)


def slugify(text: str) -> str:
    """Python-Markdown's toc slug (MkDocs' default): ASCII, word characters, spaces to hyphens."""
    text = re.sub(r"`|\*\*|<[^>]+>", "", text)
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def anchors(path: Path) -> set[str]:
    text = FENCE.sub("", path.read_text(encoding="utf-8"))
    found = {slugify(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.*?)\s*#*\s*$", text, re.M)}
    return found | set(re.findall(r'<a id="([^"]+)"', text))


def test_hand_written_links_resolve() -> None:
    """Every relative link of the hand-written pages names an existing file, and its #anchor a heading there."""
    bad = []
    for rel in HAND_WRITTEN:
        page = ROOT / rel
        text = FENCE.sub("", page.read_text(encoding="utf-8"))
        text = re.sub(r"`[^`\n]*`", "", text)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            file_part, _, anchor = target.partition("#")
            dest = (page.parent / file_part).resolve() if file_part else page
            if not dest.exists():
                bad.append(f"{rel}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                bad.append(f"{rel}: {target} (no such anchor)")
    assert not bad, "broken links:\n" + "\n".join(bad)


# ---------------------------------------------------------------------------------------------------------------
# slow tier: run them


@dataclass
class Page:
    path: Path
    workdir: Path
    env: dict[str, str]
    log: list[str] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)


def _option(argv: list[str], name: str) -> int | None:
    return argv.index(name) if name in argv else None


def _set_option(argv: list[str], name: str, value: str) -> None:
    i = _option(argv, name)
    if i is None:
        argv += [name, value]
    else:
        argv[i + 1] = value


def tiny_sweep(src: Path, dst: Path) -> None:
    """A copy of sweep file ``src`` small enough for the test: 2 policies, 1 seed, 1 short episode, 1 point."""
    spec = yaml.safe_load(src.read_text())
    spec["policies"] = list(spec["policies"])[:2]
    seeds = spec.get("seeds", 1)
    spec["seeds"] = [seeds[0] if isinstance(seeds, list) else 0]
    spec["episodes"] = 1
    kwargs = dict(spec.get("env_kwargs") or {})
    kwargs["episode_seconds"] = min(float(kwargs.get("episode_seconds", 1.0)), 1.0)
    spec["env_kwargs"] = kwargs
    if spec.get("grid"):
        spec["grid"] = {k: list(v)[:1] for k, v in spec["grid"].items()}
    if spec.get("random"):
        spec["samples"] = 1
    dst.write_text(yaml.safe_dump(spec))


_CACHE: dict[str, str] = {}


def _cli_text(args: list[str], env: dict[str, str]) -> str:
    key = " ".join(args)
    if key not in _CACHE:
        _CACHE[key] = subprocess.run(["biped", *args], capture_output=True, text=True, env=env, timeout=120).stdout
    return _CACHE[key]


def reduce(argv: list[str], page: Page) -> tuple[list[str] | None, Path, str]:
    """(argv to run or None to skip, cwd, note) for one command of ``page``."""
    cwd = page.workdir
    if argv[0] in ("pip", "pip3") or argv[:3] == ["python", "-m", "pip"]:
        return None, cwd, "skipped: install command"
    if argv[:3] == ["python", "-m", "pytest"]:
        paths = [a for a in argv[3:] if not a.startswith("-")]
        extra = [] if paths or FULL else ["--collect-only"]
        return [*argv, "-p", "no:cacheprovider", *extra], ROOT, "collect only" if extra else ""
    if argv[0] != "biped" or FULL:
        return argv, cwd, ""
    argv = list(argv)
    command = argv[1]
    note = "reduced"
    if command == "train":
        _set_option(argv, "--timesteps", "8192" if "--resume" in argv else "4096")
        quick = ["eval.freq=0", "checkpoint.freq=0"] + ([] if "--resume" in argv else ["n_epochs=1"])
        i = _option(argv, "--set")
        if i is None:
            argv += ["--set", *quick]
        else:
            argv[i + 1:i + 1] = quick
    elif command == "sweep":
        if "ray" in argv and importlib.util.find_spec("ray") is None:
            return None, cwd, "skipped: Ray is not installed"
        if _option(argv, "--resume") is None:
            src = next(a for a in argv[2:] if a.endswith((".yaml", ".yml")))
            dst = page.workdir / f"tiny-{len(page.log)}-{Path(src).name}"
            tiny_sweep(cwd / src, dst)
            argv[argv.index(src)] = str(dst)
    elif command in ("eval", "compare", "push-sweep"):
        if command != "push-sweep":
            _set_option(argv, "--episodes", "1")
            j = _option(argv, "--num-envs")
            if j is not None:
                argv[j + 1] = "1"
        if command == "compare":
            if "--push-sweep" in argv:
                argv.remove("--push-sweep")
            j = _option(argv, "--trials")
            if j is not None:
                del argv[j:j + 2]
        elif command == "push-sweep":
            _set_option(argv, "--trials", "1")
            env = _option(argv, "--env")
            if env is not None and "Walk" in argv[env + 1]:
                _set_option(argv, "--tol", "8")
    elif command == "fall-rate":
        _set_option(argv, "--episodes", "1")
        _set_option(argv, "--num-envs", "1")
        j = _option(argv, "--impulses")
        if j is not None:
            argv[j + 1] = argv[j + 1].split(",")[0]
    elif command == "bench":
        if _option(argv, "--steps") is None:
            argv += ["--steps", "20"]
        if _option(argv, "--num-envs") is not None:
            _set_option(argv, "--num-envs", "1,4")
    elif command == "reproduce" and argv[2] in DEFERRED:
        listed = _cli_text(["list"], page.env)
        helptext = _cli_text(["reproduce", "--help"], page.env)
        problems = [] if re.search(rf"^\s+{re.escape(argv[2])}\s", listed, re.M) else [f"{argv[2]} not in biped list"]
        problems += [f"option {a} not in biped reproduce --help" for a in argv[3:]
                     if a.startswith("--") and a not in helptext]
        if "--robot" in argv and argv[argv.index("--robot") + 1] not in helptext:
            problems.append(f"robot {argv[argv.index('--robot') + 1]} not in biped reproduce --help")
        if problems:
            page.failures.append(f"{' '.join(argv)}: " + "; ".join(problems))
        return None, cwd, f"checked, not run ({DEFERRED[argv[2]]}; BIPED_DOCS_FULL=1 runs it)"
    else:
        note = ""
    if "--quiet" not in argv and command not in ("list", "snapshot"):
        argv.append("--quiet")
    return argv, cwd, note


def page_items(page: Page) -> list[tuple[str, str, str]]:
    """(language, command, dedupe key) of each command and snippet of ``page``, in document order."""
    items = []
    for lang, body in blocks(page.path):
        if lang == "bash":
            items += [("bash", c, " ".join(tokens(c))) for c in bash_commands(body)]
        elif lang == "python":
            items.append(("python", body, body))
    return items


#: dedupe key -> the page that runs it: the first page, in document order, that has it
OWNERS: dict[str, str] = {}


def assign_owners(pages: list[Page]) -> None:
    for page in pages:
        for _, _, key in page_items(page):
            OWNERS.setdefault(key, str(page.path.relative_to(ROOT)))


def claim(key: str, page: Page) -> str | None:
    """None if ``page`` runs ``key``, else the page that does."""
    owner = OWNERS.get(key, str(page.path.relative_to(ROOT)))
    return None if owner == str(page.path.relative_to(ROOT)) else owner


OUTPUT_OPTIONS = ("--out", "--json", "--markdown", "--plot", "--video", "--run-dir", "--resume")


def absolute_outputs(argv: list[str]) -> list[str]:
    return [f"{a} {b}" for a, b in zip(argv, argv[1:]) if a in OUTPUT_OPTIONS and os.path.isabs(b)]


def run_page(page: Page) -> Page:
    for lang, text, key in page_items(page):
        if lang == "python":
            script = page.workdir / f"snippet_{len(page.log)}.py"
            script.write_text(text)
            command = f"python {shlex.quote(str(script))}"
        else:
            command = text
        argv = tokens(command)
        if argv[0] == "export":
            for assignment in argv[1:]:
                name, _, value = assignment.partition("=")
                page.env[name] = value
            page.log.append(f"  0.0 s  {command}")
            continue
        if absolute_outputs(argv):
            page.failures.append(f"{command}: absolute output path ({', '.join(absolute_outputs(argv))}); a docs "
                                 "command must write relative to the working directory")
            page.log.append(f"  FAIL   {command}  (absolute output path, not run)")
            continue
        if "&&" in argv:  # only `pip install ... && ...` lines chain commands in the docs
            if argv[0] in ("pip", "pip3"):
                page.log.append(f"  skip   {command}  (install command)")
            else:
                page.failures.append(f"{command}: chains commands; give one command per line")
            continue
        stateful = any(t == "--resume" or t.startswith("sb3:") or "runs/" in t for t in argv)
        owner = None if stateful else claim(key, page)
        if owner is not None:
            page.log.append(f"  same   {command[:100]}  (run for {owner})")
            continue
        run, cwd, note = reduce(argv, page)
        if run is None:
            page.log.append(f"  skip   {command}  ({note})")
            continue
        start = time.perf_counter()
        proc = subprocess.run(run, cwd=cwd, env=page.env, capture_output=True, text=True, timeout=600)
        seconds = time.perf_counter() - start
        page.log.append(f"{seconds:5.1f} s  {shlex.join(run)}" + (f"  ({note})" if note else ""))
        if proc.returncode != 0:
            tail = (proc.stdout + proc.stderr)[-2000:]
            page.failures.append(f"{command}\n  ran: {shlex.join(run)}\n  rc {proc.returncode}:\n{tail}")
    return page


GENERATED = ("docs/envs/", "docs/agents/", "docs/api/", "docs/cli.md")


def is_generated(path: Path) -> bool:
    rel = path.relative_to(ROOT).as_posix()
    return rel.startswith(GENERATED[:3]) or rel == GENERATED[3]


@pytest.mark.slow
@pytest.mark.parametrize("group", ["hand-written", "generated"])
def test_docs_commands(group: str, tmp_path: Path) -> None:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MUJOCO_GL", "egl")
    env["PYTHONUNBUFFERED"] = "1"
    pages = []
    for path in doc_files():
        if is_generated(path) != (group == "generated"):
            continue
        if not any(lang in ("bash", "python") for lang, _ in blocks(path)):
            continue
        workdir = Path(tempfile.mkdtemp(prefix=path.stem + "-", dir=tmp_path))
        (workdir / "configs").symlink_to(ROOT / "configs")
        pages.append(Page(path, workdir, dict(env)))
    if not pages:
        pytest.skip(f"no bash or python blocks in the {group} pages")
    # temporary files of the commands (SB3's logger folders, Ray's session) in a short folder of the test's own
    # (Ray's socket paths must stay below 108 bytes)
    scratch = Path(tempfile.mkdtemp(prefix="docs-"))
    for page in pages:
        page.env["TMPDIR"] = str(scratch)
    assign_owners(sorted(pages, key=lambda p: doc_files().index(p.path)))
    start = time.perf_counter()
    # the longest pages first, two at a time
    pages.sort(key=lambda p: -sum(len(b) for _, b in blocks(p.path)))
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        done = list(pool.map(run_page, pages))
    report = []
    for page in sorted(done, key=lambda p: p.path):
        report.append(str(page.path.relative_to(ROOT)))
        report += page.log
    print("\n".join(report) + f"\ntotal {time.perf_counter() - start:.0f} s")
    shutil.rmtree(scratch, ignore_errors=True)
    failures = [f"{p.path.relative_to(ROOT)}: {f}" for p in done for f in p.failures]
    assert not failures, "\n\n".join(failures)
