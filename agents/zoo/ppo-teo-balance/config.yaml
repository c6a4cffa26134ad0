env: biped_envs/TEOBalance-v0
algo: ppo
seed: 0
residual:
  policy: balance
  policy_kwargs: {}
config:
  total_timesteps: 800000
  num_envs: 16
  vec_env: native
  policy: MlpPolicy
  torch_threads: 1
  env_kwargs:
    pushes: true
    push_impulse:
    - 20.0
    - 55.0
  residual_scale: 1.0
  normalize:
    obs: true
    reward: true
    clip_obs: 10.0
    clip_reward: 10.0
    gamma: 0.99
  eval:
    freq: 100000
    episodes: 4
    seed: 10000
  checkpoint:
    freq: 50000
    keep: 20
  learning_rate:
    schedule: linear
    start: 0.0003
    end: 0.0
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -1.8
  target_kl: 0.03
  residual_space: task
