# 200 cells: TEOBalance under mild randomization, forward pelvis push at 0.5 s (README, Sweeps):
# biped sweep configs/sweeps/teo_push_mild.yaml --backend local --workers 2 --out out/sweep
env: biped_envs/TEOBalance-v0
policies: [balance, 'balance[ankle_gain=0]']
seeds: 10
episodes: 1
env_kwargs: {episode_seconds: 2.5, randomization: mild}
grid:
  push_schedule:
  - - [0.5, 10.0, 0.0]
  - - [0.5, 15.0, 0.0]
  - - [0.5, 20.0, 0.0]
  - - [0.5, 25.0, 0.0]
  - - [0.5, 30.0, 0.0]
  - - [0.5, 35.0, 0.0]
  - - [0.5, 40.0, 0.0]
  - - [0.5, 45.0, 0.0]
  - - [0.5, 50.0, 0.0]
  - - [0.5, 55.0, 0.0]
