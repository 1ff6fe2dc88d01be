"""Seconds numba spends compiling (or loading from its cache) kernels inside a block.

A trial's ``wall_time_s`` leaves them out: the first trial after install compiles the per-tick
kernels (tens of seconds), which measures the install, not the planner or the trial. Numba
announces each compile as a ``numba:compile`` event; a TimingListener adds up the outermost ones.
"""

from __future__ import annotations

from typing import Any


class JitClock:
    """``with JitClock() as jit: ...``; ``jit.seconds`` is the compile and load time so far."""

    def __enter__(self) -> JitClock:
        """Start listening to numba's compile events."""
        from numba.core import event

        self._listener = event.TimingListener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *_: Any) -> None:
        """Stop listening."""
        from numba.core import event

        event.unregister("numba:compile", self._listener)

    @property
    def seconds(self) -> float:
        """Seconds spent in (outermost) numba compiles since the block began."""
        return float(self._listener.duration) if self._listener.done else 0.0
