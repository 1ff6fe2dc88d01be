"""The report's figures drawn in a few forked processes: each figure is independent and CPU-bound.

A reproduce store's 14 figures take about 4 s of one core. ``draw_all`` forks up to ``workers``
processes (default: min(2, cores)) that inherit the jobs (no pickling of the observations) and
return only the PNG paths, heaviest jobs first, while this process does other work (``meanwhile``:
the report's claim tests and text); one worker, one job, or a platform without fork draws in this
process. A failing figure raises here as it would in process.
"""

from __future__ import annotations

import gc
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")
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


def _nothing() -> None:
    """No work beside the drawing."""


def draw_all(jobs: Sequence[FigureJob], workers: int | None = None,
             meanwhile: Callable[[], T] = _nothing) -> tuple[dict[str, Path | None], T]:
    """Run every job, and ``meanwhile`` in this process while the workers draw (after them without
    workers); returns key -> the path each job wrote (None: nothing to draw) and what ``meanwhile`` returned."""
    global _JOBS
    n = min(len(jobs), workers if workers is not None else min(DEFAULT_WORKERS, os.cpu_count() or 1))
    if n <= 1 or "fork" not in mp.get_all_start_methods():
        made = {j.key: j.draw(*j.args) for j in jobs}
        return made, meanwhile()
    _JOBS = jobs
    gc.freeze()  # the parsed store is never garbage: keep the workers' collections off it (and its pages shared)
    pool = ProcessPoolExecutor(n, mp_context=mp.get_context("fork"))
    try:
        futures = {i: pool.submit(_draw, i) for i in sorted(range(len(jobs)), key=lambda i: -jobs[i].weight)}
        extra = meanwhile()
        made = {j.key: futures[i].result() for i, j in enumerate(jobs)}
    finally:
        pool.shutdown(wait=True, cancel_futures=True)  # a failure stops the drawing not yet started
        _JOBS = ()
        gc.unfreeze()
    return made, extra
