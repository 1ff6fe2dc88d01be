"""Output locks: two runs writing the same ``--out`` or ``--record`` at once is refused, not lost.

A run takes an exclusive ``flock`` on ``<output>.lock`` beside each output before any work;
a second run that finds one held exits 2 naming the output and the holder's pid. The kernel
drops the lock when a process dies, so a killed run never leaves a stale lock behind. Folders
made for a lock are removed again when the run leaves them empty (a refused run creates nothing).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterable, Iterator
from pathlib import Path

from epso.errors import InputError

LOCK_SUFFIX = ".lock"


def lock_path(output: Path) -> Path:
    """The lock file of an output file: ``FILE.lock`` beside it."""
    return output.with_name(output.name + LOCK_SUFFIX)


@contextlib.contextmanager
def locked_outputs(outputs: Iterable[tuple[str, Path]]) -> Iterator[None]:
    """Hold an exclusive lock on every (flag, path) output for the duration of the block."""
    made: list[Path] = []
    try:
        with contextlib.ExitStack() as stack:
            for flag, path in outputs:
                made += _make_parents(path.parent)
                stack.enter_context(_locked(flag, path))
            yield
    finally:
        for d in reversed(made):  # deepest first; a folder the run wrote into is kept
            with contextlib.suppress(OSError):
                d.rmdir()


def _make_parents(d: Path) -> list[Path]:
    """Make ``d`` and its missing parents; returns the folders made, outermost first."""
    missing = []
    probe = d.absolute()
    while not probe.exists():
        missing.append(probe)
        probe = probe.parent
    d.mkdir(parents=True, exist_ok=True)
    return missing[::-1]


@contextlib.contextmanager
def _locked(flag: str, output: Path) -> Iterator[None]:
    """One output's lock; the lock file is removed again when the block ends."""
    path = lock_path(output)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise InputError(f"{flag}: {output}: another epso-sim run (pid {holder}) is writing it") from None
        if _same_file(fd, path):
            break
        os.close(fd)  # the holder removed the file between our open and lock: take the new one
    try:
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)


def _same_file(fd: int, path: Path) -> bool:
    """True when the open descriptor is still the file at ``path`` (not one unlinked meanwhile)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    return os.fstat(fd).st_ino == st.st_ino
