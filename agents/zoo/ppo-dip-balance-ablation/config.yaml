env: biped_envs/DoublePendulum-v0
algo: ppo
seed: 0
residual:
  policy: model-matching
  policy_kwargs:
    kp:
    - 25
    - 400
    kd:
    - 10
    - 40
config:
  total_timesteps: 1100000
  num_envs: 16
  vec_env: native
  policy: MlpPolicy
  torch_threads: 1
  env_kwargs:
    task: balance
    base: foot
    config: envs/double_pendulum_foot_push_ablation.yaml
  residual_scale: 0.3
  normalize:
    obs: true
    reward: true
    clip_obs: 10.0
    clip_reward: 10.0
    gamma: 0.995
  eval:
    freq: 50000
    episodes: 16
    seed: 10000
  checkpoint:
    freq: 50000
    keep: 2
  learning_rate:
    schedule: constant
    value: 0.0002
  n_steps: 128
  batch_size: 1024
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -4.5
