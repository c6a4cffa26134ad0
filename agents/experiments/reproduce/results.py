"""The output every reproduction writes: ``results.json`` (with the versions it ran on) and ``report.md``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ...provenance import versions


def write_results(out: Path, title: str, body: list[str], results: dict[str, Any]) -> Path:
    """Add ``versions`` to ``results``, write it to ``out/results.json`` and the report (``# title``, the ``body``
    lines, the versions) to ``out/report.md``; return the report's path."""
    results["versions"] = versions()
    (out / "results.json").write_text(json.dumps(results, indent=2))
    report = out / "report.md"
    report.write_text("\n".join([f"# {title}", ""] + body + ["", f"Versions: {results['versions']}", ""]))
    return report
