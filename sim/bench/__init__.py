"""Speed figures for this machine, each against a baseline measured in the same process.

Two-core machines shared with other work are noisy, so no figure here is an absolute
promise: every one comes with an in-process baseline and their ratio, and the goals are
set on ratios. One module per part, also run alone by ``scripts/bench_*.py``:

* ``planning``: the vectorised swarm against a per-particle Python loop of the same update
  (same random numbers, so the loop must find the same best waypoints), ``plan()`` time
  per planner and fitness evaluations per second;
* ``physics``: raw ``mj_step`` rate of a scene with and without the rangefinders;
* ``trial``: the trial loop's physics steps per second against raw ``mj_step`` on the same
  model, wall time per trial and sim-seconds per wall-second;
* ``recording``: trial wall time with and without the rerun recorder, and the file size;
* ``estimators``: the compiled particle filter (amcl) against its numpy reference on the same
  recorded ticks, and the ekf's and dead reckoning's cost beside it;
* ``figures`` turns each part's numbers into Figures; ``report`` runs them all (``run_bench``)
  and formats the table of ``epso-sim bench``.

The package may import epso, sim.scene.build, sim.estimation, sim.trial, sim.trial.observer and sim.recording; nothing
outside imports its modules' private names.
"""

from sim.bench.common import PSO_PLANNERS, SCENARIO
from sim.bench.figures import Figure, figure
from sim.bench.physics import StepRate, bench_physics, step_rate
from sim.bench.planning import bench_plans, bench_swarm
from sim.bench.recording import bench_recording
from sim.bench.report import QUICK, SECTIONS, BenchSettings, format_report, machine_info, run_bench
from sim.bench.trial import TrialRepeat, bench_trial, trial_medians, trial_repeat

__all__ = [
    "PSO_PLANNERS", "QUICK", "SCENARIO", "SECTIONS", "BenchSettings", "Figure", "StepRate", "TrialRepeat",
    "bench_physics", "bench_plans", "bench_recording", "bench_swarm", "bench_trial", "figure", "format_report",
    "machine_info", "run_bench", "step_rate", "trial_medians", "trial_repeat",
]
