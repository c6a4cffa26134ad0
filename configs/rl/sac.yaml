# SAC (Haarnoja et al. 2018, arXiv:1801.01290) hyperparameters for `biped train --algo sac`.
# `default` applies to every env; an entry keyed by env id is merged over it. Literal values only;
# schedules as data over the configured total_timesteps. Override any key: --set key=value (dotted for nested).
default:
  total_timesteps: 300000
  num_envs: 4
  vec_env: native            # native | dummy | subproc
  policy: MlpPolicy
  torch_threads: 1
  env_kwargs: {}
  residual_scale: 0.3
  normalize: {obs: true, reward: false, clip_obs: 10.0, clip_reward: 10.0, gamma: 0.99}
  eval: {freq: 20000, episodes: 4, seed: 10000}
  checkpoint: {freq: 20000, keep: 2}
  learning_rate: {schedule: constant, value: 3.0e-4}
  buffer_size: 300000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [256, 256]}
