"""The estimators part: the compiled particle filter (``amcl``) against its numpy reference on the same ticks.

One short nominal-realism trial of thesis-env1 (straight start-goal paths, so no planning) records
what the robots' estimator was given each tick (``record_inputs``); the same ticks are then fed to
the registered ``amcl`` and to sim.estimation.amcl.PlainAmcl, each from the same seed, in turn
``repeats`` times (medians of CPU time). Both must give the same estimates (the max difference is
reported); the ekf and dead reckoning are timed on the same ticks for scale.
scripts/fixtures/record_amcl_ticks.py stores such a recording as the kernels' test fixture.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from typing import Any

import numpy as np

from epso.scenario.model import load_scenario
from sim.bench.common import SCENARIO, Tick, tick_once
from sim.bench.figures import Figure, figure
from sim.estimation import ESTIMATORS, EstimatorContext, Measurements

OTHERS = ("ekf", "odometry")
"""Estimators timed beside amcl on the same ticks (for scale; no baseline of their own)."""


def record_inputs(scenario: str = SCENARIO, time_limit: float = 10.0, seed: int = 0,
                  realism: str = "nominal") -> tuple[EstimatorContext, list[Measurements]]:
    """The estimator context and every tick's measurements of a straight-path ``realism`` trial with amcl."""
    from sim.trial.loop import run_loop
    from sim.trial.run import trial_stages
    from sim.trial.settings import run_settings

    s = load_scenario(scenario)
    paths = [np.array([r.start, r.goal], float) for r in s.robots]
    settings = run_settings(time_limit_s=time_limit, realism=realism, localisation="amcl")
    _, st = trial_stages(s, "straight", seed, settings=settings, plan=paths)
    real, ticks = st.real, []
    inner = real.estimator

    class Recorder:
        """The trial's estimator, keeping what it is given."""

        def update(self, m: Measurements) -> np.ndarray:
            ticks.append(m)
            return inner.update(m)

    real.estimator = Recorder()
    run_loop(st.backend, st.track, st.avoid, st.monitor, None, None, None, float(time_limit), real)
    return inner.ctx, ticks


def replay(factory: Any, ctx: EstimatorContext, ticks: list[Measurements], seed: int = 1) -> tuple[np.ndarray, float]:
    """Estimates (T, R, 3) of a fresh estimator (from ``factory``, the rng seeded by ``seed``) fed ``ticks``,
    and the CPU seconds of its updates."""
    est = factory(dataclasses.replace(ctx, rng=np.random.default_rng(seed)))
    out = []
    c0 = time.process_time()
    for m in ticks:
        out.append(est.update(m))
    return np.array(out), time.process_time() - c0


def bench_estimators(time_limit: float, repeats: int, tick: Tick | None = None) -> dict[str, Any]:
    """CPU per tick of the compiled amcl and of its numpy reference on the same recorded ticks (medians of
    ``repeats`` interleaved rounds), their largest estimate difference, and the ekf's and odometry's cost."""
    from sim.estimation.amcl import PlainAmcl

    ctx, ticks = record_inputs(time_limit=time_limit)
    compiled = ESTIMATORS.get("amcl")
    replay(compiled, ctx, ticks[:5])  # the kernels load (or compile) outside the timing
    rounds: dict[str, list[float]] = {"amcl": [], "plain": []}
    diff = 0.0
    for _ in range(max(1, repeats)):
        a, ca = replay(compiled, ctx, ticks)
        b, cb = replay(PlainAmcl, ctx, ticks)
        rounds["amcl"].append(ca)
        rounds["plain"].append(cb)
        diff = max(diff, float(np.abs(a - b).max()))
    tick_once(tick)
    n = len(ticks)
    out = {"ticks": n, "robots": int(len(ctx.start)), "time_limit_s": time_limit, "repeats": max(1, repeats),
           "scan_rays": 0 if ctx.scan_angle is None else int(len(ctx.scan_angle)), "same_estimate_max_diff_m": diff,
           "cpu_s_rounds": rounds}
    for name, r in rounds.items():
        out[f"{name}_ms_per_tick"] = 1e3 * statistics.median(r) / max(n, 1)
    for name in OTHERS:
        out[f"{name}_ms_per_tick"] = 1e3 * replay(ESTIMATORS.get(name), ctx, ticks)[1] / max(n, 1)
    return out


def estimator_figures(e: dict[str, Any]) -> list[Figure]:
    """The compiled amcl's CPU per tick against the numpy filter on the same ticks; the ekf and dead
    reckoning against the compiled amcl."""
    amcl = e["amcl_ms_per_tick"]
    return [figure("amcl per tick", amcl, "ms", e["plain_ms_per_tick"], "numpy amcl, same ticks"),
            *(figure(f"{name} per tick", e[f"{name}_ms_per_tick"], "ms", amcl, "compiled amcl") for name in OTHERS)]
