# Robustness under the randomization presets: biped sweep configs/sweeps/robustness_dip.yaml --workers 2 --out out/robustness-dip
env: biped_envs/DoublePendulum-v0
policies: [model-matching, ppo-dip-balance]
seeds: [0]
episodes: 20
env_kwargs: {task: balance, base: foot, config: envs/double_pendulum_foot.yaml}
grid:
  randomization: [none, mild, strong]
