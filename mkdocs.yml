# The documentation site: `pip install -e ".[docs]"`, then `mkdocs serve` (or `mkdocs build --strict`, as .ci/run does).
# Generated pages (do not edit by hand; regenerate):
#   docs/envs/     python -m biped_envs.cards --out docs/envs       (--renders, --baselines: the slow parts)
#   docs/agents/   python -m agents.cards --out docs/agents
#   docs/cli.md    python -m agents.cli_reference --out docs/cli.md
# The README stays a separate file (not part of the site).
site_name: biped-envs
site_description: ZMP-aware Gymnasium environments for biped balance and gait on MuJoCo
docs_dir: docs
site_dir: site
strict: false   # CI passes --strict

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: light mode

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.highlight
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: google
            # the code's docstrings mix Google sections with reST roles; griffe's per-parameter warnings
            # (undocumented types, names it cannot match) would fail --strict without adding anything
            docstring_options:
              warnings: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

validation:
  omitted_files: info
  absolute_links: info
  unrecognized_links: info

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Installation: install.md
  - Architecture: architecture.md
  - Concepts: concepts.md
  - Metrics: metrics.md
  - Environments:
      - envs/index.md
      - AnklePrototype-v0: envs/ankle-prototype-v0.md
      - DoublePendulum-v0: envs/double-pendulum-v0.md
      - TEOBalance-v0: envs/teo-balance-v0.md
      - TEOSquat-v0: envs/teo-squat-v0.md
      - HOAP3Walk-v0: envs/hoap3-walk-v0.md
      - TEOWalk-v0: envs/teo-walk-v0.md
      - HOAP3Joystick-v0: envs/hoap3-joystick-v0.md
      - TEOJoystick-v0: envs/teo-joystick-v0.md
  - Controllers: controllers.md
  - RL: rl.md
  - Shipped agents:
      - agents/index.md
      - ppo-ankle: agents/ppo-ankle.md
      - ppo-dip-balance: agents/ppo-dip-balance.md
      - ppo-dip-balance-ablation: agents/ppo-dip-balance-ablation.md
      - ppo-teo-balance: agents/ppo-teo-balance.md
      - residual-hoap3-walk: agents/residual-hoap3-walk.md
  - Randomization: randomization.md
  - Sweeps and Ray: sweeps.md
  - Benchmarks: benchmarks.md
  - Results:
      - results/index.md
      - Push recovery: results/push-recovery.md
      - Free-foot double pendulum: results/dip-free-foot.md
      - TEO walking: results/teo-walk.md
      - Shipped agents: results/agents.md
      - Robustness: results/robustness.md
      - Gait checks: results/gait-checks.md
      - Models: results/models.md
      - Torso emulator: results/paper-torso.md
      - "Report: thesis-sip": results/thesis-sip/report.md
      - "Report: thesis-dip": results/thesis-dip/report.md
      - "Report: thesis-teo-squat": results/thesis-teo-squat/report.md
      - "Report: thesis-hoap3-walk": results/thesis-hoap3-walk/report.md
      - "Report: paper-torso, HOAP-3": results/paper-torso-hoap3/report.md
      - "Report: paper-torso, TEO": results/paper-torso-teo/report.md
  - CLI reference: cli.md
  - API reference:
      - api/index.md
      - Environments and vector envs: api/envs.md
      - Tasks: api/tasks.md
      - Gait: api/gait.md
      - Robots: api/robots.md
      - Pushes and randomization: api/randomization.md
      - Rendering, config, validation: api/support.md
      - Policy protocol: api/policy.md
  - FAQ: faq.md
  - Sources: sources.md
