"""``biped reproduce NAME --out DIR``: rerun the source documents' experiments.

* ``thesis-sip``, ``thesis-dip``, ``thesis-teo-squat`` (the thesis's pendulums and TEO's knee bends):
  :mod:`.thesis`.
* ``thesis-hoap3-walk`` (thesis §6.4.2): :mod:`.walk`.
* ``paper-torso`` (Mohamed, Gravez, Ouezdou, torso emulation, option ``robot``): :mod:`.torso`.

Each writes ``DIR/report.md``, ``DIR/results.json`` (with a ``metrics`` object; :mod:`.results`) and figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from .thesis import thesis_dip, thesis_sip, thesis_teo_squat
from .torso import paper_torso
from .walk import thesis_hoap3_walk

#: experiment name -> (runner ``runner(out, progress=True, **options) -> report path``, one-line description)
EXPERIMENTS: dict[str, tuple[Callable[..., Path], str]] = {
    "thesis-sip": (thesis_sip, "ankle prototype, ±10° steps, model matching vs corrected vs PID vs LQR"),
    "thesis-dip": (thesis_dip, "double pendulum, smooth references, controllers + eigenvalue check"),
    "thesis-teo-squat": (thesis_teo_squat, "TEO bends its knees twice in 8 s: CoM tracking, ZMP, joint curves"),
    "thesis-hoap3-walk": (thesis_hoap3_walk, "HOAP-3 walks 12 steps of 8 cm: cart-table and multibody ZMP, joints"),
    "paper-torso": (paper_torso, "waist wrench of the walking robot, couplings k1 k2, RPPP emulator replay, RR/RPP"),
}
