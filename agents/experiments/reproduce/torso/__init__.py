"""``biped reproduce paper-torso [--robot hoap3|teo] [--com-height M]``: the torso-emulator paper as a walking
experiment.

Source: B. Mohamed, F. Gravez, F. B. Ouezdou, "Emulation of the Human Torso Dynamic Effects During Walking Gait",
IEEE RO-MAN workshop (Laboratoire de Robotique de Paris).  The paper embeds a walking manikin's 13-DOF upper body at
O, measures its wrench on the lower limbs (Fig. 3), finds ``Mx = k1 Fz`` (k1 > 0) and ``Mz = k2 Fx`` (k2 < 0)
(eqs. 1-2), shows that RR and RPP mechanisms reproduce only some components (Figs. 5, 7) and that the RPPP of
Fig. 8 / Table 3 reproduces all six (Figs. 9-10) with joint motions periodic in the gait (Fig. 11).

Here, with the robot's walking env (``servo_interpolation`` :data:`.runs.SERVO_INTERPOLATION` in every walk) and the
``zmp-preview`` policy (paper axes throughout the report: x walking
direction, y vertical, z lateral, :mod:`biped_envs.torso_wrench`):

1. **Measure**: walk with ``torso="full"`` and the gait-synchronized upper-body motion
   (``upper_body_motion="gait"``: arm swing, trunk motion); the waist's 6-axis sensor gives the wrench of the
   pelvis on the upper body at O, in the pelvis frame (:func:`biped_envs.robots.torso.waist_wrench`), read at
   every physics step by replaying each control step bitwise (:func:`.runs.physics_steps`): the values the
   simulation computed, of which the env's read-out after a control step is the last.
2. **Couplings**: least-squares ``Mx = k1 Fz + c1`` and ``Mz = k2 Fx + c2`` with R^2
   (:func:`biped_envs.torso_wrench.fit_couplings`).
3. **Inverse problem**: the measured wrench contains the pelvis' own motion carrying the upper body; the emulator
   on the same pelvis carries that part itself, so its joints must produce the rest: the paper's fixed-base
   wrench.  The upper body is embedded at O on a fixed base and animated with the joints recorded in the walk
   (:func:`.dynamics.fixed_base_wrench`, inverse dynamics).  The RPPP's four inputs (the paper's My, Fx, Fy, Fz) are
   reproduced exactly when the emulator's CoM and vertical angular momentum follow the upper body's (the GSE's
   first integrals, :func:`biped_envs.torso_wrench.rppp_inverse_momentum`; no double integration of a force, so no
   drift over the whole walk); periodicity is checked over the steady gait cycles.
4. **Replay**: the same walk with ``torso="emulator"`` on those trajectories (``emulator_trajectory``) and with
   ``torso="rigid"``; the emulator's measured wrench against the full torso's, per component RMS error as a
   fraction of the full torso's range (Figs. 9-10); pelvis trajectory and ZMP of the three options.  Also both
   torsos moved along the full walk's recorded pelvis motion (:func:`.dynamics.moving_base_wrench`), which compares the
   mechanisms without the closed-loop walks' own difference; the closed-loop comparison without the samples
   within :data:`.metrics.IMPACT_WINDOW` of any touch-down (the impacts' spikes, shifted by the walks' touch-down
   timing); and the full torso's walk again with its gait-motion amplitudes changed by :data:`.runs.PERTURBATION`,
   the closed loop's own sensitivity to a negligible change of the upper body's motion.
5. **Negative results**: RR (inputs My, Mz) and RPP (inputs My, Fy, Fz) with the paper's Tables 1-2 scaled to the
   robot like the emulator (masses x M / 54 kg, lengths x a / 0.35 m, inertias x both), on the same target:
   per-component relative RMS error (:func:`biped_envs.torso_wrench.reproduction_errors`).

Writes ``report.md``, ``results.json`` (``metrics``: ``k1``, ``k2``, ``r2_k1``, ``r2_k2``, ``rel_rms_Fx`` ..
``rel_rms_Mz``, ``zmp_diff_rms_mm``, ...), ``emulator_trajectory.npz`` and PNG figures.

Modules, one concern each: :mod:`.dynamics` (inverse dynamics of the waist wrench), :mod:`.emulator` (the
emulator's parameters and the inverse problem), :mod:`.runs` (the walks), :mod:`.metrics` (every number, the
wrench comparisons from one table), :mod:`.report` and :mod:`.figures`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..results import write_results
from .emulator import emulator_design
from .figures import write_figures
from .metrics import torso_metrics
from .report import report_lines
from .runs import ROBOTS, SERVO_INTERPOLATION, comparison_walks, walk_kwargs


def paper_torso(out: Path, progress: bool = True, robot: str = "hoap3", com_height: float | None = None) -> Path:
    """Run the experiment (module docstring) for ``robot`` (``"hoap3"`` or ``"teo"``) and write the report; every
    walk on :func:`.runs.walk_kwargs` (``com_height`` in m: the walks' CoM height instead of the robot's choice)."""
    base = walk_kwargs(robot, com_height)  # checks robot and com_height
    env_id = ROBOTS[robot]
    out.mkdir(parents=True, exist_ok=True)
    say = print if progress else (lambda *a, **k: None)
    design = emulator_design(env_id)
    walks = comparison_walks(env_id, design, base, say)
    sol = walks.solution
    np.savez(out / "emulator_trajectory.npz", t=walks.full["t"], q=sol.q, qd=sol.qd, qdd=sol.qdd)
    r = torso_metrics(walks, design)
    figures = write_figures(out, walks, r)
    results = {"experiment": "paper-torso", "robot": robot, "env": env_id,
               "env_kwargs": {k: {"servo_interpolation": SERVO_INTERPOLATION, **base, **v} for k, v in {
                   "full": {"torso": "full", "upper_body_motion": "gait"},
                   "emulator": {"torso": "emulator", "emulator_trajectory": "emulator_trajectory.npz"},
                   "rigid": {"torso": "rigid"}}.items()},
               "policy": "zmp-preview", "metrics": r.metrics, "lower_body": r.lower, "reproduction_table": r.table,
               "figures": figures}
    return write_results(out, f"Reproduction: torso emulator (Mohamed, Gravez, Ouezdou), {robot}",
                         report_lines(env_id, r), results)
