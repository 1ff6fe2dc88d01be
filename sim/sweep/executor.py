"""The executor protocol and registry: where a sweep's trial groups run.

An executor takes groups of trials (``sim.sweep.worker.run_group`` runs each), keeps up to
``slots`` of them in flight, and hands back finished outcomes. ``local`` (a process pool on
this machine) and ``ray`` (a Ray cluster, or a local Ray) are registered here; a new one is
a class with this shape and one ``register_executor`` call.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from epso.registry import Registry
from sim.sweep.expand import Trial
from sim.sweep.worker import WorkerResult


class WorkerLost(RuntimeError):
    """A worker died (killed, out of memory, crashed) with trials in flight."""


@dataclass(frozen=True)
class ExecutorOptions:
    """What the command line says about the executor."""

    workers: int
    address: str | None = None
    record_dir: str | None = None


class Executor(Protocol):
    """Runs trial groups; the runner keeps at most ``slots`` in flight."""

    slots: int
    """Groups that run at once; the runner keeps ``depth`` (an optional attribute, at least ``slots``;
    ``slots`` when absent) submitted and unfinished."""

    def submit(self, group: Sequence[Trial]) -> None:
        """Start (or queue) one group (the runner never has more than ``depth`` unfinished)."""

    def wait(self, timeout: float) -> list[list[WorkerResult]]:
        """Outcomes of groups finished within ``timeout`` s (maybe none); WorkerLost if a worker died."""

    def close(self, now: bool = False) -> None:
        """Release the workers; ``now`` kills trials still running."""


ExecutorFactory = Callable[[ExecutorOptions], Executor]
EXECUTORS: Registry[ExecutorFactory] = Registry("--executor")
"""Name -> factory; the built-in ones are "module:attribute" entries imported when first used."""
EXECUTORS.register("local", "sim.sweep.local:LocalExecutor")
EXECUTORS.register("ray", "sim.sweep.ray_executor:RayExecutor")


def register_executor(name: str) -> Callable[[ExecutorFactory], ExecutorFactory]:
    """Decorator: make an executor class available as ``--executor name``."""
    return EXECUTORS.register(name)


executor_names = EXECUTORS.names
"""Registered executor names (the registry's own listing)."""


def make_executor(name: str, options: ExecutorOptions) -> Executor:
    """Start the executor called ``name``; ParameterError in the registry's one wording otherwise."""
    return EXECUTORS.get(name)(options)
