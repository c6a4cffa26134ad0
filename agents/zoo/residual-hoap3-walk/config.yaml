env: biped_envs/HOAP3Walk-v0
algo: ppo
seed: 0
residual:
  policy: zmp-preview
  policy_kwargs:   # the base's resolved settings (defaults included) at training time
    com_iterations: 1
    second_stage: false
    second_stage_gain: 0.3
    deflection_compensation: 0.0
    velocity_feedforward: 0.0
    dcm_gain: 0.0
    dcm_max_shift: 0.0
    step_adjustment: false
    swing_tilt_compensation: 0.0
    step_gain: 0.5
    step_max_growth: 3.0
    step_deadband: 0.005
    step_freeze: 0.25
    step_max_forward: 0.12
    step_max_backward: 0.06
    step_min_width: 0.078
    step_max_width: 0.14
config:
  total_timesteps: 800000
  num_envs: 8
  vec_env: native
  policy: MlpPolicy
  torch_threads: 1
  env_kwargs:
    config: envs/hoap3_walk_push.yaml
    pushes: true
  residual_scale: 1.0
  normalize:
    obs: true
    reward: true
    clip_obs: 10.0
    clip_reward: 10.0
    gamma: 0.995
  eval:
    freq: 100000
    episodes: 16
    seed: 10000
  checkpoint:
    freq: 50000
    keep: 20
  learning_rate:
    schedule: linear
    start: 0.0003
    end: 0.0
  n_steps: 256
  batch_size: 512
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
    log_std_init: -1.6
  target_kl: 0.03
  residual_space: task
