"""Progress for long commands: a tqdm bar on stderr when it is a TTY; off a TTY nothing, or (for
commands that can run for minutes, ``lines=True``) a plain line every tenth of the run, once the run
has taken ``after_s`` (so a short trial's stderr stays as it was: logs and CI see the long ones)."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator


def sim_time_bar(label: str, lines: bool = False, after_s: float = 0.0) -> contextlib.AbstractContextManager[
        Callable[[float, float], None] | None]:
    """A context giving a ``progress(sim_time, limit)`` callback: a tqdm bar on a TTY stderr; off a TTY
    None, or with ``lines`` a callback printing ``label: S/L sim-s (P %), E s elapsed`` every 10 %
    (the first only after ``after_s`` seconds of wall time)."""
    if not sys.stderr.isatty():
        return contextlib.nullcontext(_lines(label, after_s) if lines else None)
    return _bar(label)


def _lines(label: str, after_s: float = 0.0) -> Callable[[float, float], None]:
    """Off-TTY progress: one stderr line each time another tenth of the limit is simulated, once
    ``after_s`` of wall time has passed."""
    import time

    t0, shown = time.perf_counter(), [0]

    def progress(sim_time: float, limit: float) -> None:
        tenth = int(10 * min(sim_time, limit) / limit) if limit > 0 else 10
        if tenth > shown[0] and time.perf_counter() - t0 >= after_s:
            shown[0] = tenth
            print(f"{label}: {sim_time:.0f}/{limit:.0f} sim-s ({10 * tenth} %), "
                  f"{time.perf_counter() - t0:.0f} s elapsed", file=sys.stderr, flush=True)

    return progress


@contextlib.contextmanager
def _bar(label: str) -> Iterator[Callable[[float, float], None]]:
    """The tqdm bar behind ``sim_time_bar``, created on the first call (when the limit is known)."""
    from tqdm import tqdm

    holder: list = []

    def progress(sim_time: float, limit: float) -> None:
        if not holder:
            holder.append(tqdm(total=limit, unit="sim-s", desc=label, file=sys.stderr, leave=False,
                               bar_format="{desc}: {n:.0f}/{total:.0f} sim-s |{bar}| {elapsed}"))
        holder[0].n = min(sim_time, limit)
        holder[0].refresh()

    try:
        yield progress
    finally:
        if holder:
            holder[0].close()
