"""Worker scaling: time the same trials on 1, 2, ... workers in one process (for ``epso-sim bench``).

Each count runs the whole list through the real driver (executor, SQLite store in a temporary
directory). The local forkserver (which imports the trial stack once) is started before the
first timing, so every count pays only for forking its workers and running; ratios against
the 1-worker run of the same call are what to compare.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass

from sim.sweep.executor import ExecutorOptions
from sim.sweep.expand import Trial
from sim.sweep.forkserver import start_forkserver
from sim.sweep.runner import run_sweep


@dataclass(frozen=True)
class Throughput:
    """One worker count's run: trials, wall time, trials per second, speedup over the first count."""

    workers: int
    trials: int
    wall_s: float
    trials_per_s: float
    speedup: float
    cpu_s: float = 0.0
    """Worker CPU seconds: wall x workers / cpu_s below 1 means the workers waited for a core."""


def thesis_trials(runs: int = 1, blocks: Sequence[str] = ("comparison",)) -> list[Trial]:
    """A realistic workload for the bench: the thesis sweep's ``blocks`` with ``runs`` seeds."""
    from sim.sweep.expand import expand
    from sim.sweep.reproduce import thesis_sweep

    return [t for t in expand(thesis_sweep(runs)) if t.spec["block"] in blocks]


def time_workers(trials: Sequence[Trial], workers: int, executor: str = "local") -> tuple[float, int, float]:
    """Wall seconds to run ``trials`` on ``workers`` workers (fresh store), trials stored, worker CPU seconds."""
    with tempfile.TemporaryDirectory(prefix="epso-scaling-") as tmp:
        started = time.perf_counter()
        summary = run_sweep(trials, tmp, sweep_name="scaling", executor=executor,
                            options=ExecutorOptions(workers=workers), progress=False)
        return time.perf_counter() - started, summary.stored, summary.cpu_s


def worker_scaling(
    trials: Sequence[Trial], counts: Sequence[int] = (1, 2), executor: str = "local", repeats: int = 1
) -> list[Throughput]:
    """Throughput per worker count, each against the first count's wall time.

    With ``repeats`` > 1 the counts are interleaved (1, 2, 1, 2, ...) and each count's median
    wall time is used, so a change in the machine's other load hits every count alike.
    """
    if executor == "local":
        start_forkserver()
    walls: dict[int, list[float]] = {n: [] for n in counts}
    cpus: dict[int, list[float]] = {n: [] for n in counts}
    stored: dict[int, int] = {}
    for _ in range(max(1, repeats)):
        for n in counts:
            wall, stored[n], cpu = time_workers(trials, n, executor)
            walls[n].append(wall)
            cpus[n].append(cpu)
    out: list[Throughput] = []
    for n in counts:
        wall = statistics.median(walls[n])
        base = out[0].wall_s if out else wall
        out.append(Throughput(n, stored[n], wall, stored[n] / wall if wall > 0 else 0.0,
                              base / wall if wall > 0 else 0.0, statistics.median(cpus[n])))
    return out
