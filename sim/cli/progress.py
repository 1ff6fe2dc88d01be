"""Progress bars for long commands: tqdm on stderr when it is a TTY, nothing otherwise."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator


def sim_time_bar(label: str) -> contextlib.AbstractContextManager[Callable[[float, float], None] | None]:
    """A context giving a ``progress(sim_time, limit)`` callback: a tqdm bar on a TTY stderr, else None."""
    if not sys.stderr.isatty():
        return contextlib.nullcontext(None)
    return _bar(label)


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
