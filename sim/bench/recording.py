"""Recording figures: trial wall time with and without the rerun recorder, and the file size."""

from __future__ import annotations

import os
import statistics
import time
from typing import Any

from epso.planners import plan
from epso.scenario.model import load_scenario
from sim.bench.common import SCENARIO, Tick, tick_once
from sim.trial.observer import TrialObserver

VARIANTS = ("none", "null", "record")


class _HookTimer(TrialObserver):
    """Forwards every observer hook to a recorder and adds up the wall seconds spent inside them."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seconds = 0.0

    def _call(self, name: str, *args: Any) -> None:
        t0 = time.perf_counter()
        getattr(self.inner, name)(*args)
        self.seconds += time.perf_counter() - t0

    def on_start(self, *args: Any) -> None:
        self._call("on_start", *args)

    def on_step(self, *args: Any) -> None:
        self._call("on_step", *args)

    def on_rays(self, *args: Any) -> None:
        self._call("on_rays", *args)

    def on_event(self, *args: Any) -> None:
        self._call("on_event", *args)

    def on_finish(self, *args: Any) -> None:
        self._call("on_finish", *args)


def _timed_trial(scenario: Any, plan_: Any, dynamics: str, observer: Any, time_limit: float | None) -> dict:
    """Wall, process CPU (all threads) and main-thread CPU seconds of one trial."""
    from sim.trial import run_settings, run_trial

    c0, m0, t0 = os.times(), time.thread_time(), time.perf_counter()
    result = run_trial(scenario, plan_.planner, plan_.seed,
                       settings=run_settings(dynamics=dynamics, time_limit_s=time_limit), plan=plan_, observer=observer)
    wall, m1, c1 = time.perf_counter() - t0, time.thread_time(), os.times()
    cpu = (c1.user - c0.user) + (c1.system - c0.system)
    return {"wall": wall, "cpu": cpu, "main_cpu": m1 - m0, "result": result}


def bench_recording(
    scenario_name: str = SCENARIO,
    planner: str = "epso",
    seed: int = 1,
    repeats: int = 7,
    dynamics: str = "mujoco",
    keep_every: int = 1,
    flush_every: int | None = None,
    time_limit: float | None = None,
    tick: Tick | None = None,
) -> dict:
    """Median figures of the three variants, overhead ratios, the recorder's own cost and file size.

    Variants (one pre-computed plan, planning left out, which makes the relative overhead
    stricter), in rotating order each repeat: ``none`` (no observer), ``null`` (NullObserver:
    the loop's own observer work), ``record`` (TrialRecorder, what ``--record`` does)."""
    import tempfile
    from pathlib import Path

    from sim.recording import DEFAULT_FLUSH_EVERY, TrialRecorder

    flush_every = DEFAULT_FLUSH_EVERY if flush_every is None else flush_every
    scenario = load_scenario(scenario_name)
    plan_ = plan(scenario, planner, seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trial.rrd"
        _timed_trial(scenario, plan_, dynamics, None, time_limit)  # warm-up: imports, caches

        def make_recorder() -> TrialRecorder:
            return TrialRecorder(path, keep_every=keep_every, flush_every=flush_every)

        runs, own, recorder = _run_variants(scenario, plan_, dynamics, make_recorder, repeats, time_limit, tick)
        size = path.stat().st_size
        steps = recorder.steps_recorded
    result = runs["none"][-1]["result"]
    med = {v: {m: statistics.median(r[m] for r in runs[v]) for m in ("wall", "cpu", "main_cpu")} for v in VARIANTS}
    best = {v: min(r["wall"] for r in runs[v]) for v in VARIANTS}
    paired = [r["wall"] / n["wall"] - 1.0 for r, n in zip(runs["record"], runs["none"], strict=True)]
    return {
        "scenario": scenario_name,
        "planner": planner,
        "seed": seed,
        "dynamics": dynamics,
        "status": result.status,
        "sim_time_s": result.sim_time_s,
        "sim_steps": result.sim_steps,
        "robots": len(scenario.robots),
        "recorded_steps": steps,
        "keep_every": keep_every,
        "flush_every": flush_every,
        "repeats": repeats,
        "wall_s": {v: round(med[v]["wall"], 4) for v in VARIANTS},
        "wall_s_min": {v: round(best[v], 4) for v in VARIANTS},
        "wall_s_all": {v: [round(r["wall"], 4) for r in runs[v]] for v in VARIANTS},
        "cpu_s": {v: round(med[v]["cpu"], 4) for v in VARIANTS},
        **_overheads(med, best, paired),
        "recorder_own_share_of_wall": round(statistics.median(own), 4),
        "file_bytes": size,
        "bytes_per_recorded_step": round(size / max(steps, 1), 1),
    }


def _overheads(med: dict, best: dict, paired: list[float]) -> dict[str, float]:
    """Wall-time overheads of recording: median, best-of and paired, against no observer and NullObserver."""
    return {
        "overhead_record_vs_none": round(med["record"]["wall"] / med["none"]["wall"] - 1.0, 4),
        "overhead_record_vs_null": round(med["record"]["wall"] / med["null"]["wall"] - 1.0, 4),
        "overhead_null_vs_none": round(med["null"]["wall"] / med["none"]["wall"] - 1.0, 4),
        "overhead_min_record_vs_none": round(best["record"] / best["none"] - 1.0, 4),
        "paired_overhead_record_vs_none": round(statistics.median(paired), 4),
    }


def _run_variants(
    scenario: Any, plan_: Any, dynamics: str, make_recorder: Any, repeats: int, time_limit: float | None,
    tick: Tick | None,
) -> tuple[dict[str, list[dict]], list[float], Any]:
    """Each variant ``repeats`` times in rotating order; the recorder's own share of wall time per
    recorded run; the last recorder (for its step count)."""
    from sim.trial.observer import NullObserver

    runs: dict[str, list[dict]] = {v: [] for v in VARIANTS}
    own: list[float] = []
    recorder = None
    for k in range(repeats):
        for variant in VARIANTS[k % 3 :] + VARIANTS[: k % 3]:
            timer = None
            observer: Any = None
            if variant == "null":
                observer = NullObserver()
            elif variant == "record":
                recorder = make_recorder()
                observer = timer = _HookTimer(recorder)
            run = _timed_trial(scenario, plan_, dynamics, observer, time_limit)
            runs[variant].append(run)
            if timer is not None:
                own.append((timer.seconds + max(run["cpu"] - run["main_cpu"], 0.0)) / run["wall"])
        tick_once(tick)
    return runs, own, recorder
