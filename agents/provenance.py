"""Where a result came from: installed package versions (reports, bench and eval JSON)."""

from __future__ import annotations

from importlib import metadata
from typing import Mapping

#: report key -> distribution name, for evaluation and reproduction results
RESULT_PACKAGES = {name: name for name in ("biped-envs", "mujoco", "gymnasium", "numpy", "scipy",
                                           "stable-baselines3", "torch")}


def package_versions(packages: Mapping[str, str], keep_missing: bool = False) -> dict[str, str | None]:
    """``{key: version of distribution}`` for ``packages``; one not installed is None with
    ``keep_missing``, else left out."""
    out: dict[str, str | None] = {}
    for key, dist in packages.items():
        try:
            out[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            if keep_missing:
                out[key] = None
    return out
