# PPO (Schulman et al. 2017, arXiv:1707.06347) hyperparameters for `biped train --algo ppo`.
# `default` applies to every env; an entry keyed by env id is merged over it. Literal values only;
# schedules as data over the configured total_timesteps. Override any key: --set key=value (dotted for nested).
default:
  total_timesteps: 1000000
  num_envs: 8
  vec_env: native            # native | dummy | subproc
  policy: MlpPolicy
  torch_threads: 1           # deterministic CPU runs: same seed and num_envs -> same curve
  env_kwargs: {}
  residual_scale: 0.3        # --residual: action = clip(base + residual_scale * a, -1, 1)
  normalize: {obs: true, reward: true, clip_obs: 10.0, clip_reward: 10.0, gamma: 0.99}
  eval: {freq: 50000, episodes: 4, seed: 10000}   # freq in env steps (all rows together)
  checkpoint: {freq: 50000, keep: 2}
  learning_rate: {schedule: linear, start: 3.0e-4, end: 0.0}
  n_steps: 256               # per env and rollout
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}

# Shipped agent ppo-ankle: a residual on the PID (`--residual pid`), trained on a tracking-only reward
# (rl/ankle_tracking_env.yaml; the default reward's ZMP terms penalize the torque that holds the lean).
# Plain PPO from scratch with the default reward did not keep the 10 kg / 1 m pendulum upright in 150k steps.
biped_envs/AnklePrototype-v0:
  env_kwargs: {config: rl/ankle_tracking_env.yaml}
  total_timesteps: 300000
  num_envs: 16
  n_steps: 256
  batch_size: 1024
  gamma: 0.98
  learning_rate: {schedule: linear, start: 5.0e-4, end: 0.0}
  normalize: {gamma: 0.98}
  eval: {freq: 25000, episodes: 4, seed: 10000}
  checkpoint: {freq: 25000, keep: 2}
  residual_scale: 0.3

# Shipped agent ppo-dip-balance: a residual on the ZMP-clipped model matching with a stiff hip
# (`--residual model-matching --residual-kwargs "kp=[25,400]" "kd=[10,40]"`), balance on the free foot with the
# ZMP-stability rewards (env kwargs task=balance base=foot config=envs/double_pendulum_foot.yaml). The computed-torque
# law with one kp makes the light trunk ~40x softer per unit of residual than the ankle (1 N m holds 8 deg of hip at
# kp 25); kp 400 at the hip conditions the residual. Exploration std e^-4.5 of the residual (0.0033 of the torque
# range, 2.6 N m at the ankle): ankle-torque noise of 0.01 (8 N m) rocks the foot on its contact and the base falls
# within 1-2 s. gamma 0.995: a 2 s horizon at 100 Hz, so that a fall after a push (every 2-4 s) outweighs posture terms.
biped_envs/DoublePendulum-v0:
  total_timesteps: 700000
  num_envs: 16
  n_steps: 128
  batch_size: 1024
  gamma: 0.995
  gae_lambda: 0.95
  normalize: {gamma: 0.995}
  eval: {freq: 50000, episodes: 16, seed: 10000}
  checkpoint: {freq: 50000, keep: 2}
  residual_scale: 0.3
  policy_kwargs: {net_arch: [64, 64], log_std_init: -4.5}

# Shipped agent ppo-teo-balance: a task-space residual on the capture-point controller (`--residual balance`,
# residual_space: task): the policy's 10 outputs are a shift of the desired CoP of up to 5 cm (ankle strategy), a
# trunk lean through both hips of up to 15 deg pitch / 6 deg roll (hip strategy) and a placement of each sole
# relative to the pelvis of up to 10 / 6 cm and a lift of up to 5 cm (stepping; BalancePolicy.act_corrected), on
# standing balance under random pelvis pushes of 20-55 N s from any direction (every 2-4 s, 0.1 s each; the env's
# default ZMP-stability rewards of configs/envs/teo_balance.yaml). The range starts above the ankle-only bound in -x
# and reaches beyond it in every direction (m omega d = 31.8 / 14.6 / 38.0 / 37.2 N s, +x / -x / +y / -y): pushes
# that `balance` recovers anyway carry no learning signal (a run with 10-55 N s did less well, see the agent README).
# Exploration std e^-1.8 = 0.17: white noise of std 0.1 / 0.22 / 0.37 on the ten corrections changes balance's falls
# under 10-30 N s pushes from 8 to 9 / 10 / 14 of 25 episodes. The shipped model is the run's 650k-step checkpoint,
# chosen on validation seeds 1000-1049 (agents/zoo/ppo-teo-balance/README.md).
biped_envs/TEOBalance-v0:
  env_kwargs: {pushes: true, push_impulse: [20.0, 55.0]}
  total_timesteps: 800000
  num_envs: 16
  n_steps: 256
  batch_size: 1024
  gamma: 0.99
  learning_rate: {schedule: linear, start: 3.0e-4, end: 0.0}
  target_kl: 0.03
  normalize: {gamma: 0.99}
  eval: {freq: 100000, episodes: 4, seed: 10000}
  checkpoint: {freq: 50000, keep: 20}
  residual_space: task
  residual_scale: 1.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.8}

# Shipped agent residual-hoap3-walk: a task-space residual on the walking pattern generator (`--residual
# zmp-preview`, residual_space: task): the policy's 2 outputs are a ZMP shift of up to 3 cm made by the ankles
# (ZMPPreviewPolicy.act_corrected), on 6-step walks under random pelvis pushes (configs/envs/hoap3_walk_push.yaml,
# env kwarg pushes=true) with the walk task's default reward (alive, progress, ZMP and capture-point margins).
# Exploration std e^-1.6 = 0.2 (0.6 cm of ZMP shift): white noise of that size changes zmp-preview's falls by 1 of 16
# pushed episodes, 0.4 by 2 of 16. The first version's residual on all 28 servo targets (normalized joint ranges)
# did not beat its base in five runs: noise of std 0.04 there already shortened the pushed episodes by a fifth
# (agents/zoo/residual-hoap3-walk/README.md).
biped_envs/HOAP3Walk-v0:
  env_kwargs: {config: envs/hoap3_walk_push.yaml, pushes: true}
  total_timesteps: 800000
  num_envs: 8
  n_steps: 256
  batch_size: 512
  gamma: 0.995              # a 2 s horizon: the fall that a push causes comes 0.5-1.5 s later (0.99: 300k-step run, 22/50 falls)
  learning_rate: {schedule: linear, start: 3.0e-4, end: 0.0}
  target_kl: 0.03
  normalize: {gamma: 0.995}
  eval: {freq: 100000, episodes: 16, seed: 10000}
  checkpoint: {freq: 50000, keep: 20}
  residual_space: task
  residual_scale: 1.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.6}
