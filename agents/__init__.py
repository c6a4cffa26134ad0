"""Controllers and agents for biped-envs, all behind one Policy protocol (see agents.policy).

Layers, each importing only those below it (tests/test_imports.py checks it):

* policies: the protocol and base classes (:mod:`agents.policy`), the classical controllers
  (:mod:`agents.controllers`, their registry :mod:`agents.controllers.registry`), the scoring of a policy
  on an env (:mod:`agents.evaluate`), the RL library (:mod:`agents.rl`) and any policy by name
  (:mod:`agents.registry`);
* experiments (:mod:`agents.experiments`): comparisons, push sweeps, sweeps, the bench, figures and the
  reproductions of the source documents;
* the ``biped`` command line (:mod:`agents.cli`).

Importing ``agents`` registers the biped_envs ids (it imports ``biped_envs``, which is light);
torch and stable-baselines3 are imported only by the RL modules that need them.
"""

import biped_envs  # noqa: F401  (registers the environment ids with Gymnasium)
