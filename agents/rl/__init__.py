"""Reinforcement learning on the biped envs with stable-baselines3 (PPO, SAC).

Modules, one job each: :mod:`.vec_env` (SB3 ``VecEnv`` over the native vector env, and the
DummyVecEnv / SubprocVecEnv alternatives), :mod:`.config` (hyperparameter files, ``--set``
overrides, schedules), :mod:`.residual` (residual actions on top of a classical controller),
:mod:`.run_env` (a run's vector env, residual wrapper included), :mod:`.train` (the training run and its
run directory), :mod:`.ray_backend` (the env rows in Ray actors), :mod:`.artifact` (a run directory as a
:class:`~agents.policy.Policy`, shipped agents). The command line (``biped train``) is :mod:`agents.cli.train`.

Importing this package imports neither torch nor stable-baselines3; the modules do.
"""
