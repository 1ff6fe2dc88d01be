"""The ``ray`` executor: the same trial function on a Ray cluster (extra ``ray``).

``--address ADDR`` joins a running cluster (``ray start --head`` on one node, ``ray start
--address=...`` on the others); without it a local Ray with ``--workers`` CPUs is started.
Every node needs the project installed (``pip install "epso-sim[ray]"``); scenario files
given by path travel with the trial, built-in scenarios and generated floors are rebuilt.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from epso.errors import InputError
from sim.sweep.executor import ExecutorOptions, WorkerLost, register_executor
from sim.sweep.expand import Trial
from sim.sweep.worker import WorkerResult, run_group


@register_executor("ray")
class RayExecutor:
    """Trial groups as Ray tasks (one CPU each)."""

    def __init__(self, options: ExecutorOptions) -> None:
        """Connect to ``options.address`` or start a local Ray with ``options.workers`` CPUs."""
        try:
            import ray
        except ImportError:
            raise InputError('--executor: ray is not installed (pip install "epso-sim[ray]")') from None
        self.ray = ray
        if options.address:
            try:
                ray.init(address=options.address, log_to_driver=False)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise InputError(f"--address: cannot join the Ray cluster at {options.address} ({exc})") from None
            cpus = int(ray.cluster_resources().get("CPU", 1))
            self.slots = max(1, int(options.workers)) if options.workers else cpus
        else:
            self.slots = max(1, int(options.workers))
            ray.init(num_cpus=self.slots, include_dashboard=False, log_to_driver=False)
        self.task = ray.remote(num_cpus=1, max_retries=0)(run_group)
        self.record_dir = options.record_dir
        self.pending: list[Any] = []

    def submit(self, group: Sequence[Trial]) -> None:
        """Send one group to the cluster."""
        self.pending.append(self.task.remote(list(group), self.record_dir))

    def wait(self, timeout: float) -> list[list[WorkerResult]]:
        """Outcomes of the groups that finish within ``timeout`` seconds."""
        if not self.pending:
            return []
        ready, self.pending = self.ray.wait(self.pending, num_returns=1, timeout=timeout)
        if ready and self.pending:
            more, self.pending = self.ray.wait(self.pending, num_returns=len(self.pending), timeout=0)
            ready += more
        out = []
        for ref in ready:
            try:
                out.append(self.ray.get(ref))
            except self.ray.exceptions.RayError as exc:
                raise WorkerLost(f"a Ray worker failed ({exc.__class__.__name__})") from None
        return out

    def close(self, now: bool = False) -> None:
        """Cancel what is still running when ``now``; disconnect (a local Ray stops)."""
        if now:
            for ref in self.pending:
                self.ray.cancel(ref, force=True)
        self.ray.shutdown()
