"""The ``local`` executor: a pool of long-lived worker processes on this machine.

Workers fork from a forkserver that has imported the trial stack once and run a one-second
warm-up trial (sim.sweep.preload: mujoco, scipy, the planners, the backends), then each runs
many trial groups with the planners' map caches warm. Workers ignore SIGINT: Ctrl-C reaches
the whole process group, and it is the driver that decides to stop after the trials in flight.

Workers die with their driver, even a ``kill -9``'d one: the forkserver asks the kernel for
SIGKILL when the driver goes (PR_SET_PDEATHSIG, set in sim.sweep.preload), and each worker for
SIGKILL when the forkserver goes; the resource tracker then sees its pipe close and exits.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from sim.sweep.executor import ExecutorOptions, WorkerLost, register_executor
from sim.sweep.expand import Trial
from sim.sweep.forkserver import die_with_parent, forkserver_pid, pool_context, start_forkserver
from sim.sweep.worker import WorkerResult, run_group


def _worker_init(forkserver: int) -> None:
    """In each worker: leave Ctrl-C to the driver (it stops after the trials in flight), and die
    with the forkserver (which dies with the driver)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(forkserver if forkserver > 0 else None)


@register_executor("local")
class LocalExecutor:
    """A ProcessPoolExecutor of ``workers`` long-lived processes."""

    def __init__(self, options: ExecutorOptions) -> None:
        """Start the forkserver and the pool (workers fork at the first submit)."""
        self.slots = max(1, int(options.workers or os.cpu_count() or 1))
        self.depth = 2 * self.slots
        """Groups the driver keeps submitted: one queued behind each running one, taken by the worker
        the moment it finishes (the first signal's stop waits for these too)."""
        self.record_dir = options.record_dir
        start_forkserver()
        self.pool = ProcessPoolExecutor(self.slots, mp_context=pool_context(), initializer=_worker_init,
                                        initargs=(forkserver_pid(),))
        self.pending: set[Future] = set()

    def submit(self, group: Sequence[Trial]) -> None:
        """Queue one group on the pool."""
        try:
            self.pending.add(self.pool.submit(run_group, list(group), self.record_dir))
        except BrokenProcessPool as exc:
            raise WorkerLost(f"a worker process died ({exc})") from None

    def wait(self, timeout: float) -> list[list[WorkerResult]]:
        """Outcomes of the groups that finish within ``timeout`` seconds."""
        if not self.pending:
            return []
        done, self.pending = wait(self.pending, timeout=timeout, return_when=FIRST_COMPLETED)
        out = []
        for f in done:
            try:
                out.append(f.result())
            except BrokenProcessPool as exc:
                raise WorkerLost(f"a worker process died ({exc})") from None
        return out

    def close(self, now: bool = False) -> None:
        """Shut the pool down; ``now`` kills the worker processes first."""
        if now:
            for p in multiprocessing.active_children():
                p.kill()
        self.pool.shutdown(wait=not now, cancel_futures=True)
