# Robustness under the randomization presets: biped sweep configs/sweeps/robustness_teo.yaml --workers 2 --out out/robustness-teo
env: biped_envs/TEOBalance-v0
policies: [balance, "balance[ankle_gain=0]", ppo-teo-balance]
seeds: [0]
episodes: 20
grid:
  randomization: [none, mild, strong]
