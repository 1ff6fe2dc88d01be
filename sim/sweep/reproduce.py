"""The thesis study: models/sweeps/thesis.yaml (plus generated floors when asked), then the report."""

from __future__ import annotations

from pathlib import Path

from epso.errors import InputError
from epso.paths import SWEEPS_DIR
from sim.sweep.schema import Sweep, load_sweep, merge_sweeps

THESIS_SWEEP = SWEEPS_DIR / "thesis.yaml"
GENERALISATION_SWEEP = SWEEPS_DIR / "generalisation.yaml"


def thesis_sweep(runs: int, with_generated: bool = False) -> Sweep:
    """The thesis sweep with ``runs`` seeds per setting, with the generated-floor blocks if asked."""
    sweep = load_sweep(THESIS_SWEEP)
    if with_generated:
        if not GENERALISATION_SWEEP.is_file():
            raise InputError(f"--with-generated: {GENERALISATION_SWEEP}: not there (needs epso.generate)")
        sweep = merge_sweeps(sweep, load_sweep(GENERALISATION_SWEEP))
    return sweep.with_runs(runs)


def write_report(store_dir: str | Path) -> Path | None:
    """``sim.report.write_report(store_dir)`` when the report package is there, else None."""
    try:
        from sim.report import write_report as report
    except ImportError:
        return None
    return report(store_dir)
