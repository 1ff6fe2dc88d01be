"""sim.report: turn a results store (DIR/results.sqlite) into DIR/report.md and PNG figures.

Owns: reading trials from the store (``load``), per-robot observations and the metric
catalogue (``observations``, ``metrics``), statistics (``stats``: rates, summaries, the t
distribution and the t-tests), the claim file schema (``claims``), tests against margins and
verdicts (``verdicts``), the side-by-side
with the thesis' tables (``thesis``), figures (``figures``, ``overlay``) and the markdown
writer (``markdown``); ``write.write_report`` ties them together.

May import: epso (errors, scenario loading for the overlay's map), the sweep store's read
functions, numpy, scipy.special (not scipy.stats: its import costs about 1 s of CPU),
matplotlib (Agg), pydantic, yaml. Never mujoco or rerun: a report is computed from the store alone.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["write_report"]


def write_report(store_dir: str | Path, **kwargs: Any) -> Path:
    """Write STORE_DIR/report.md and its figures; returns the report's path (see sim.report.write)."""
    from sim.report.write import write_report as _write

    return _write(store_dir, **kwargs)
