"""The thesis study's sweep: models/sweeps/thesis.yaml plus its analysis blocks (plus generated floors when
asked).

The analysis blocks repeat the thesis comparison (mpso against epso on thesis-env1..3) under every reading of
the thesis' unstated fitness term (epso.planners.readings) and both designs: ``shared`` (epso smooths mpso's
waypoints of the same seed) and ``independent`` (``planner.swarm_stream: own``: each planner its own swarm).
The default reading's shared design is the sweep file's own ``comparison`` block; its independent design runs
the same dynamics; the other readings run planned and kinematic layers only, to keep the study's cost down.
The CLI's ``reproduce`` writes the report (sim.report), so sim.sweep never imports sim.report.
"""

from __future__ import annotations

from epso.errors import InputError
from epso.paths import SWEEPS_DIR
from epso.planners.readings import DEFAULT_READING, READINGS
from sim.sweep.schema import BlockModel, Sweep, load_sweep, merge_sweeps

OWN_STREAMS = {"planner.swarm_stream": "own"}
"""The ``independent`` design's block parameter."""
LIGHT_DYNAMICS = ["plan", "kinematic"]
"""Dynamics of the non-default readings' blocks."""

THESIS_SWEEP = SWEEPS_DIR / "thesis.yaml"
GENERALISATION_SWEEP = SWEEPS_DIR / "generalisation.yaml"


def thesis_sweep(runs: int, with_generated: bool = False, readings: bool = True) -> Sweep:
    """The thesis sweep with ``runs`` seeds per setting: the analysis blocks (every reading x both designs, or
    only the default reading's independent design without ``readings``), the generated floors if asked."""
    sweep = with_analyses(load_sweep(THESIS_SWEEP), readings)
    if with_generated:
        if not GENERALISATION_SWEEP.is_file():
            raise InputError(f"--with-generated: {GENERALISATION_SWEEP}: not there (needs epso.generate)")
        sweep = merge_sweeps(sweep, load_sweep(GENERALISATION_SWEEP))
    return sweep.with_runs(runs)


def with_analyses(sweep: Sweep, readings: bool = True) -> Sweep:
    """``sweep`` plus copies of its ``comparison`` block for each reading and design (module docstring)."""
    base = next(b for b in sweep.blocks if b.name == "comparison")
    pair = {"planners": ["mpso", "epso"], "optional_planners": []}
    blocks = [base.model_copy(update={**pair, "name": "comparison-independent", "params": dict(OWN_STREAMS),
                                      "description": "the comparison, independent design (own swarm streams)"})]
    for name in READINGS.names() if readings else ():
        if name == DEFAULT_READING:
            continue
        params = {f"planner.{k}": v for k, v in READINGS.get(name).items()}
        for suffix, extra in (("", {}), ("-independent", OWN_STREAMS)):
            blocks.append(base.model_copy(update={
                **pair, "name": f"reading-{name}{suffix}", "params": {**params, **extra},
                "dynamics": list(LIGHT_DYNAMICS),
                "description": f"the comparison, {name} reading, {'independent' if extra else 'shared'} design"}))
    blocks = [BlockModel.model_validate(b.model_dump()) for b in blocks]
    text = sweep.text + "\n# --- analysis blocks (sim.sweep.reproduce.with_analyses): " + ", ".join(
        b.name for b in blocks) + "\n"
    return Sweep(sweep.name, sweep.description, (*sweep.blocks, *blocks), sweep.source, text, sweep.skipped_planners)
