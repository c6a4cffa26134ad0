"""Where a result came from: Python and the installed package versions (reports, bench and eval JSON)."""

from __future__ import annotations

import sys
from importlib import metadata
from typing import Mapping

#: report key -> distribution name, for evaluation, training and reproduction results
RESULT_PACKAGES = {name: name for name in ("biped-envs", "mujoco", "gymnasium", "numpy", "scipy",
                                           "stable-baselines3", "torch")}


def versions(packages: Mapping[str, str] = RESULT_PACKAGES, python: bool = True,
             keep_missing: bool = False) -> dict[str, str | None]:
    """``{"python": version, key: version of distribution}`` for ``packages`` (``python=False``: without the
    Python version); a distribution not installed is None with ``keep_missing``, else left out."""
    out: dict[str, str | None] = {"python": sys.version.split()[0]} if python else {}
    for key, dist in packages.items():
        try:
            out[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            if keep_missing:
                out[key] = None
    return out
