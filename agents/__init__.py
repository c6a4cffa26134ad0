"""Controllers and agents for biped-envs, all behind one Policy protocol (see agents.policy).

Importing ``agents`` registers the biped_envs ids (it imports ``biped_envs``, which is light);
torch and stable-baselines3 are imported only by the RL modules that need them.
"""

import biped_envs  # noqa: F401  (registers the environment ids with Gymnasium)
