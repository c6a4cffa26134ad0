# Robustness under the randomization presets: biped sweep configs/sweeps/robustness_ankle.yaml --workers 2 --out out/robustness-ankle
env: biped_envs/AnklePrototype-v0
policies: [pid, ppo-ankle]
seeds: [0]
episodes: 10
grid:
  randomization: [none, mild, strong]
