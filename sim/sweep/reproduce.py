"""The thesis study's sweep: models/sweeps/thesis.yaml (plus the generated floors when asked); the CLI's
``reproduce`` then writes the report (sim.report), so sim.sweep never imports sim.report."""

from __future__ import annotations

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
