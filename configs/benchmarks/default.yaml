# Default settings of the throughput bench (agents/experiments/bench.py: run_bench). Arguments of run_bench
# (and of the CLI) override them. Short runs, several times: on a small shared machine the best
# of many short runs is a steadier figure than one long run.
steps: 200           # step() calls per timed run; one call of a vector env steps all N envs
warmup: 20           # untimed step() calls before a measurement's timed runs
repeats: 5           # timed runs per measurement: steps_per_s is the best, median_steps_per_s the median
physics_chunk: 1000  # mode "physics": at most this many physics steps per BatchSim.advance call (each
                     # restarts from the reset rows); capped at steps * frame_skip
seed: 0              # env reset seed and the seed of the pre-generated random actions
