# Default settings of the throughput bench (agents/bench.py: run_bench). Arguments of run_bench
# (and of the CLI) override them.
steps: 500           # step() calls per timed run; one call of a vector env steps all N envs
warmup: 50           # untimed step() calls before a measurement's timed runs
repeats: 3           # timed runs per measurement: steps_per_s is the best, median_steps_per_s the median
physics_chunk: 1000  # mode "physics": physics steps per mujoco.rollout call (each restarts from the initial state)
seed: 0              # env reset seed and the seed of the pre-generated random actions
