"""Model cards: one Markdown page per shipped agent (``agents/zoo/<name>/``), generated from its run directory.

::

    python -m agents.cards --out docs/agents              # the cards and the index (cheap, deterministic)
    python -m agents.cards --out docs/agents --figures    # + the learning curves (docs/images/agents/<name>.png)

A card follows the Hugging Face ``huggingface_sb3`` / RL Zoo model card: YAML front matter with ``library_name``,
``tags`` and a ``model-index`` entry (the agent's mean return on its benchmark), then usage, the environment and its
kwargs, the algorithm and the residual base, the hyperparameters (``config.yaml``), the training command and cost
(``command.txt``; steps from ``status.json``, wall time from ``progress.csv``'s ``time/time_elapsed``), the results
with their seeds and 95 % intervals (every ``compare.json`` of the zoo that scores the agent; else the last
in-training evaluation of ``eval.csv``), the learning curve (``progress.csv``, ``eval.csv``), the known limits (the
README's failure / limit sections and paragraphs), the package versions (``versions.json``) and the README itself.

This module reads the zoo's files only: it imports nothing from the rest of :mod:`agents` (which may move), only the
standard library, PyYAML and matplotlib.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import yaml

ZOO = Path(__file__).resolve().parent / "zoo"
#: README headings / paragraphs that state a limit, a failure or a miss ("Known limits")
LIMIT_WORDS = re.compile(r"\b(fail\w*|limit\w*|miss\w*|narrowly|did not|does not|not beat|drift\w*|caveat\w*)\b",
                         re.IGNORECASE)
#: metric columns of the results table (compare.json names), in this order where present
METRICS = ("return_mean", "fall_rate", "episode_length_mean", "tracking_rms_deg", "zmp_margin_min_mm",
           "zmp_margin_p5_mm", "capture_margin_min_mm", "capture_margin_p5_mm", "distance_m", "steps_completed",
           "physics_error_rate")


@dataclass(frozen=True)
class Agent:
    """The files of one shipped agent's run directory."""

    name: str
    path: Path

    def text(self, name: str) -> str:
        path = self.path / name
        return path.read_text() if path.is_file() else ""

    def json(self, name: str) -> dict[str, Any]:
        text = self.text(name)
        return json.loads(text) if text else {}

    def rows(self, name: str) -> list[dict[str, str]]:
        path = self.path / name
        if not path.is_file():
            return []
        with path.open(newline="") as f:
            return list(csv.DictReader(f))

    @property
    def config(self) -> dict[str, Any]:
        return yaml.safe_load(self.text("config.yaml") or "{}") or {}


def shipped_agents(zoo: Path = ZOO) -> list[Agent]:
    """Every run directory of the zoo (a folder with a ``config.yaml``), by name."""
    return [Agent(p.name, p) for p in sorted(zoo.iterdir()) if (p / "config.yaml").is_file()]


# ------------------------------------------------------------------------------------------------ helpers
def table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A Markdown table (``|`` in cells escaped)."""
    esc = lambda s: str(s).replace("|", "\\|").replace("\n", " ")  # noqa: E731
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def fmt(value: Any) -> str:
    """A number to 4 significant digits (ints as ints), sequences as lists, other values as YAML writes them."""
    if isinstance(value, bool) or value is None:
        return str(value).lower() if isinstance(value, bool) else "null"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {fmt(v)}" for k, v in value.items()) + "}" if value else "{}"
    return str(value)


def _float(text: str | None) -> float | None:
    try:
        value = float(text) if text not in (None, "") else None
    except ValueError:
        return None
    return value if value is not None and math.isfinite(value) else None


# ---------------------------------------------------------------------------------------------- the facts
def readme_title(agent: Agent) -> str:
    """The README's first heading without the agent's name (``"PPO residual on the PID, ..."``)."""
    first = next((line for line in agent.text("README.md").splitlines() if line.startswith("# ")), "")
    return first[2:].split(":", 1)[-1].strip() if first else agent.name


def wall_seconds(agent: Agent) -> tuple[float | None, int]:
    """(wall-clock seconds summed over the run's segments, number of segments) from ``progress.csv``: SB3 restarts
    ``time/time_elapsed`` at a resume, so each drop starts a new segment."""
    times = [t for t in (_float(r.get("time/time_elapsed")) for r in agent.rows("progress.csv")) if t is not None]
    if not times:
        return None, 0
    total, segments = 0.0, 1
    for prev, cur in zip(times, times[1:]):
        if cur < prev:
            total += prev
            segments += 1
    return total + times[-1], segments


def results(agent: Agent, zoo: Path = ZOO) -> list[dict[str, Any]]:
    """Every ``compare.json`` of the zoo that scores ``agent`` (its own first): ``{"source", "data"}``."""
    found = []
    for other in [agent] + [a for a in shipped_agents(zoo) if a.name != agent.name]:
        data = other.json("compare.json")
        if any(row.get("policy") == agent.name for row in data.get("rows", [])):
            found.append({"source": f"agents/zoo/{other.name}/compare.json", "data": data})
    return found


def mean_reward(agent: Agent, zoo: Path = ZOO) -> str:
    """``"mean +/- std"`` of the agent's return on its first benchmark (``model-index``), or the last eval's."""
    for entry in results(agent, zoo):
        for row in entry["data"]["rows"]:
            if row["policy"] == agent.name:
                m = row["metrics"]
                return f"{m['return_mean']:.2f} +/- {m['return_std']:.2f}"
    evals = agent.rows("eval.csv")
    if evals:
        return f"{float(evals[-1]['return_mean']):.2f} +/- {float(evals[-1]['return_std']):.2f}"
    return "n/a"


def known_limits(readme: str) -> list[str]:
    """The README's sections whose heading states a limit or failure, else its paragraphs that do."""
    sections = re.split(r"^(?=## )", readme, flags=re.M)
    chosen = [s.strip() for s in sections[1:] if LIMIT_WORDS.search(s.splitlines()[0])]
    if chosen:
        return [demote(s) for s in chosen]
    paragraphs = [p.strip() for p in re.split(r"\n\s*\n", readme) if p.strip()]
    return [p for p in paragraphs[1:] if LIMIT_WORDS.search(p) and not p.startswith(("    ", "|", "#"))]


def demote(markdown: str, levels: int = 1) -> str:
    """Headings one level deeper (``## x`` -> ``### x``), code blocks untouched."""
    out, fenced = [], False
    for line in markdown.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        out.append("#" * levels + line if line.startswith("#") and not fenced else line)
    return "\n".join(out)


# ------------------------------------------------------------------------------------------------ sections
def front_matter(agent: Agent, zoo: Path = ZOO) -> str:
    """The Hugging Face model-card metadata (``huggingface_sb3``'s fields) as YAML front matter."""
    config = agent.config
    env, algo = config.get("env", ""), str(config.get("algo", "")).upper()
    meta = {
        "library_name": "stable-baselines3",
        "tags": [env, "deep-reinforcement-learning", "reinforcement-learning", "stable-baselines3"],
        "model-index": [{"name": algo, "results": [{
            "task": {"type": "reinforcement-learning", "name": "reinforcement-learning"},
            "dataset": {"name": env, "type": env},
            "metrics": [{"type": "mean_reward", "value": mean_reward(agent, zoo), "name": "mean_reward",
                         "verified": False}],
        }]}],
    }
    return "---\n" + yaml.safe_dump(meta, sort_keys=False, width=1000) + "---\n"


def results_section(agent: Agent, zoo: Path = ZOO) -> str:
    """One table per benchmark that scores the agent (every policy row, the agent's in bold)."""
    parts = []
    for entry in results(agent, zoo):
        data = entry["data"]
        rows = data["rows"]
        metrics = [m for m in METRICS if any(m in r["metrics"] for r in rows)]
        sweeps = list(dict.fromkeys(d for r in rows for d in r.get("push_sweep", {})))
        header = ["policy"] + [m.replace("_", " ") for m in metrics] + [f"push {d} (N s)" for d in sweeps]
        body = []
        for r in rows:
            m = r["metrics"]
            cells = [f"**`{r['policy']}`**" if r["policy"] == agent.name else f"`{r['policy']}`"]
            for key in metrics:
                value = m.get(key)
                if value is None:
                    cells.append("")
                elif key == "return_mean":
                    cells.append(f"{value:.1f} ± {m.get('return_std', 0.0):.1f}")
                elif key == "fall_rate" and "fall_rate_ci95" in m:
                    lo, hi = m["fall_rate_ci95"]
                    cells.append(f"{value:.2f} [{lo:.2f}, {hi:.2f}]")
                else:
                    cells.append(fmt(value))
            for d in sweeps:
                sweep = r.get("push_sweep", {}).get(d)
                cells.append(f"{sweep['max_recoverable_impulse']:.2f}" if sweep else "")
            body.append(cells)
        kwargs = " ".join(f"{k}={fmt(v)}" for k, v in data.get("env_kwargs", {}).items()) or "(defaults)"
        parts.append(f"`{data['env']}` with env kwargs `{kwargs}`: {data['episodes']} episodes, episode i from "
                     f"`reset(seed={data['seed']} + i)`; return mean ± std over the episodes, fall rate with its "
                     f"95 % Wilson interval (`{entry['source']}`):\n\n" + table(header, body))
    evals = agent.rows("eval.csv")
    if evals:
        last = evals[-1]
        eval_cfg = agent.config.get("config", {}).get("eval", {})
        cells = [(k.replace("_", " "), fmt(int(x) if x.is_integer() else x)) for k, x in
                 ((k, _float(v)) for k, v in last.items()) if x is not None]
        parts.append(f"Last in-training evaluation (`eval.csv`, {eval_cfg.get('episodes', '?')} episodes from seed "
                     f"{eval_cfg.get('seed', '?')}, on the training env):\n\n" + table(("metric", "value"), cells))
    return "\n".join(parts) if parts else "No evaluation recorded.\n"


def training_section(agent: Agent) -> str:
    """The training command(s), steps, wall time and status note."""
    status = agent.json("status.json")
    wall, segments = wall_seconds(agent)
    commands = agent.text("command.txt").strip()
    cost = [("status", str(status.get("status", "?"))),
            ("env steps of the shipped model", f"{status.get('num_timesteps', 0):,}")]
    if wall is not None:
        cost.append(("wall clock (progress.csv)", f"{wall / 60:.1f} min" + (f" in {segments} segments (resumed)"
                                                                           if segments > 1 else "")))
    config = agent.config.get("config", {})
    cost += [("parallel envs", f"{config.get('num_envs', '?')} ({config.get('vec_env', '?')})"),
             ("torch threads", str(config.get("torch_threads", "?"))), ("finished", str(status.get("time", "?")))]
    note = f"\n{status['note']}\n" if status.get("note") else ""
    # a text block: the history names run directories of the training machine, not commands for a fresh clone
    return (f"```text\n{commands}\n```\n\n(`command.txt`: one line per `biped train` invocation, as it was run; a "
            "resumed run continues the run directory.)\n\n" + table(("", "value"), cost) + note)


def env_section(agent: Agent) -> str:
    """The env id, its kwargs and the algorithm / residual base."""
    config = agent.config
    env = config.get("env", "")
    kwargs = config.get("config", {}).get("env_kwargs", {}) or {}
    residual = config.get("residual") or {}
    rows = [("env", f"`{env}` ([card](../envs/{env_slug(env)}.md))"),
            ("env kwargs (training)", " ".join(f"`{k}={fmt(v)}`" for k, v in kwargs.items()) or "(defaults)"),
            ("algorithm", f"{str(config.get('algo', '')).upper()} (stable-baselines3), policy "
                          f"`{config.get('config', {}).get('policy', '?')}`"),
            ("seed", str(config.get("seed", "?")))]
    if residual:
        scale = config.get("config", {}).get("residual_scale")
        space = config.get("config", {}).get("residual_space", "action")
        rows.append(("residual base", f"`{residual.get('policy')}` with kwargs "
                                      f"`{fmt(residual.get('policy_kwargs', {}))}`; residual scale {fmt(scale)}, "
                                      f"{space} space"))
    else:
        rows.append(("residual base", "none (the policy acts alone)"))
    return table(("", "value"), rows)


def env_slug(env_id: str) -> str:
    """The env card's file stem (the same rule as :func:`biped_envs.cards.env_slug`)."""
    from biped_envs.cards import env_slug as slug

    return slug(env_id)


def model_card(agent: Agent, zoo: Path = ZOO, image_dir: str = "../images/agents") -> str:
    """The Markdown model card of ``agent``."""
    config = agent.config
    env, algo = config.get("env", ""), str(config.get("algo", "")).upper()
    hyper = yaml.safe_dump(config.get("config", {}), sort_keys=False, default_flow_style=None, width=100)
    versions = agent.json("versions.json")
    readme = agent.text("README.md")
    limits = known_limits(readme)
    body = readme.split("\n", 1)[1].strip() if readme.startswith("# ") else readme.strip()
    s = [front_matter(agent, zoo),
         f"# {agent.name}: {algo} agent on {env.split('/')[-1]}\n\n"
         f"<!-- generated by `python -m agents.cards --out docs/agents`: do not edit -->\n\n"
         f"{readme_title(agent)}. A trained **{algo}** agent (stable-baselines3) for **{env}**, shipped in "
         f"`agents/zoo/{agent.name}/`.\n",
         "## Usage\n\n```bash\n"
         f"biped eval --env {env} --policy {agent.name} --episodes 10\n"
         f"biped compare --env {env} --policies \"{(config.get('residual') or {}).get('policy', 'zero')},"
         f"{agent.name}\" --episodes 10\n```\n\n"
         f"Any training run directory works the same way as `--policy sb3:agents/zoo/{agent.name}`.\n",
         "## Environment and algorithm\n\n" + env_section(agent),
         "## Hyperparameters\n\nThe resolved training configuration (`config.yaml`'s `config`; the defaults are "
         "`configs/rl/<algo>.yaml`'s entry for the env):\n\n```yaml\n" + hyper + "```\n",
         "## Training\n\n" + training_section(agent),
         "## Results\n\n" + results_section(agent, zoo),
         f"## Learning curve\n\n![{agent.name} learning curve]({image_dir}/{agent.name}.png)\n\n"
         "Training episodes' mean return (`progress.csv`, `rollout/ep_rew_mean`, on the training env and reward) and "
         "the in-training evaluations (`eval.csv`: mean return and fall rate); the dashed line marks the shipped "
         "model's step (`status.json`).\n",
         "## Known limits\n\n" + ("\n\n".join(limits) if limits else "None stated in the README.") + "\n",
         "## Versions\n\n" + (table(("package", "version"), versions.items()) if versions else "not recorded\n"),
         f"## The agent's README\n\n<details><summary>agents/zoo/{agent.name}/README.md</summary>\n\n"
         f"{demote(body)}\n\n</details>\n"]
    return "\n".join(part.rstrip() + "\n" for part in s)


def index_page(agents: Sequence[Agent], zoo: Path = ZOO) -> str:
    """The model cards' index."""
    rows = []
    for agent in agents:
        config = agent.config
        status = agent.json("status.json")
        base = (config.get("residual") or {}).get("policy", "—")
        rows.append((f"[{agent.name}]({agent.name}.md)", f"`{config.get('env', '')}`",
                     str(config.get("algo", "")).upper(), f"`{base}`", f"{status.get('num_timesteps', 0):,}",
                     mean_reward(agent, zoo)))
    return ("# Shipped agents\n\n<!-- generated by `python -m agents.cards --out docs/agents`: do not edit -->\n\n"
            "The trained agents in `agents/zoo/` (each a `biped train` run directory without its checkpoints), one "
            "model card each: environment, algorithm and residual base, hyperparameters, training command and cost, "
            "results with seeds and intervals, learning curve, known limits.\n\n"
            + table(("agent", "env", "algo", "residual base", "steps", "mean return (benchmark)"), rows)
            + "\nRegenerate: `python -m agents.cards --out docs/agents` (`--figures` for the learning curves).\n")


# ------------------------------------------------------------------------------------------------- figures
def learning_curve(agent: Agent, path: Path) -> None:
    """Training and evaluation returns (and the evaluation fall rate) against env steps, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    progress = [(s, r) for s, r in ((_float(x.get("time/total_timesteps")), _float(x.get("rollout/ep_rew_mean")))
                                    for x in agent.rows("progress.csv")) if s is not None and r is not None]
    evals = agent.rows("eval.csv")
    fig, (ax, ax_fall) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    if progress:
        ax.plot(*zip(*progress), color="tab:blue", lw=1.2, label="training episodes (rollout/ep_rew_mean)")
    if evals:
        steps = [float(e["timesteps"]) for e in evals]
        mean = [float(e["return_mean"]) for e in evals]
        std = [_float(e.get("return_std")) or 0.0 for e in evals]
        ax.errorbar(steps, mean, yerr=std, color="tab:orange", marker="o", ms=3, lw=1, capsize=2,
                    label="evaluation (eval.csv, ± std)")
        falls = [(s, _float(e.get("fall_rate"))) for s, e in zip(steps, evals)
                 if _float(e.get("fall_rate")) is not None]
        if falls:
            ax_fall.plot(*zip(*falls), color="tab:red", marker="o", ms=3)
    from matplotlib.ticker import EngFormatter

    shipped = agent.json("status.json").get("num_timesteps")
    for axis in (ax, ax_fall):
        axis.xaxis.set_major_formatter(EngFormatter(sep=""))
        if shipped:
            axis.axvline(float(shipped), color="0.4", ls="--", lw=1, label="shipped model")
    ax.set(xlabel="env steps", ylabel="episode return", title=f"{agent.name}: return")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax_fall.set(xlabel="env steps", ylabel="fall rate", ylim=(-0.02, 1.02), title="evaluation fall rate")
    ax_fall.grid(alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


# -------------------------------------------------------------------------------------------------- driver
def generate(out: Path, figures: Path | None = None, zoo: Path = ZOO) -> list[Path]:
    """Write a card per shipped agent and the index into ``out`` (with ``figures``: the learning curves there)."""
    out.mkdir(parents=True, exist_ok=True)
    agents = shipped_agents(zoo)
    written = []
    for agent in agents:
        if figures is not None:
            path = figures / f"{agent.name}.png"
            learning_curve(agent, path)
            written.append(path)
        path = out / f"{agent.name}.md"
        path.write_text(model_card(agent, zoo))
        written.append(path)
    path = out / "index.md"
    path.write_text(index_page(agents, zoo))
    written.append(path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.cards", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/agents"), help="folder of the cards")
    parser.add_argument("--figures", action="store_true", help="also draw the learning curves")
    parser.add_argument("--images", type=Path, default=None,
                        help="folder of the figures (default: OUT/../images/agents)")
    args = parser.parse_args(argv)
    images = args.images or args.out.parent / "images" / "agents"
    for path in generate(args.out, images if args.figures else None):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
