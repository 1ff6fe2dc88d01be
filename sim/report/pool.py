"""The report's figures drawn in a few forked processes: each figure is independent and CPU-bound.

A reproduce store's 14 figures take about 4 s of one core. ``draw_all`` forks up to ``workers``
processes (default: min(2, cores)) that inherit the jobs (no pickling of the observations) and
return only the PNG paths, heaviest jobs first; one worker, one job, or a platform without fork
draws in this process. A failing figure raises here as it would in process.
"""

from __future__ import annotations

import gc
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DEFAULT_WORKERS = 2
"""Processes at most by default (the report is short; more mostly costs forks)."""


@dataclass(frozen=True)
class FigureJob:
    """One figure: its key in the report, the drawing function and its arguments (the PNG path last)."""

    key: str
    draw: Callable[..., Path | None]
    args: tuple[Any, ...]
    weight: float = 1.0
    """Its drawing time relative to a plain panel figure: the heaviest are started first, so the
    workers finish together instead of one drawing a map overlay while the other waits."""


_JOBS: Sequence[FigureJob] = ()
"""The jobs of the running ``draw_all`` (set before the fork, so workers inherit them)."""


def _draw(i: int) -> Path | None:
    """Draw job ``i`` of the inherited list (in a worker)."""
    job = _JOBS[i]
    return job.draw(*job.args)


def draw_all(jobs: Sequence[FigureJob], workers: int | None = None) -> dict[str, Path | None]:
    """Run every job; returns key -> the path it wrote (None: nothing to draw)."""
    global _JOBS
    n = min(len(jobs), workers if workers is not None else min(DEFAULT_WORKERS, os.cpu_count() or 1))
    if n <= 1 or "fork" not in mp.get_all_start_methods():
        return {j.key: j.draw(*j.args) for j in jobs}
    _JOBS = jobs
    gc.freeze()  # the parsed store is never garbage: keep the workers' collections off it (and its pages shared)
    try:
        with ProcessPoolExecutor(n, mp_context=mp.get_context("fork")) as pool:
            order = sorted(range(len(jobs)), key=lambda i: -jobs[i].weight)
            futures = {i: pool.submit(_draw, i) for i in order}
            paths = [futures[i].result() for i in range(len(jobs))]
    finally:
        _JOBS = ()
        gc.unfreeze()
    return {j.key: p for j, p in zip(jobs, paths, strict=True)}
