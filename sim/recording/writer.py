"""The one way a recording reaches disk: a rerun stream saved to ``PATH.partial``, moved to ``PATH``.

Both ``record_plan`` and ``TrialRecorder`` write through ``RrdWriter``. Closing writes the
footer and renames; it also runs at interpreter exit (``weakref.finalize``), so an exception
still leaves a complete file. A killed process leaves only ``PATH.partial`` (no footer:
``rerun rrd verify`` fails on it), never a truncated ``PATH``. ``abort`` drops the file.
"""

from __future__ import annotations

import errno
import os
import weakref
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from sim.recording.names import APPLICATION_ID, check_recording_path, partial_path

FULL_DISK_BYTES = 256 * 1024
"""Free space below which a just-written recording is taken as cut short: rerun writes from a
background thread and drops write errors, so a full disk is seen here, not as an exception."""
FLUSH_TIMEOUT_S = 120.0
FULL_DISK_FLUSH_TIMEOUT_S = 2.0
"""rerun's flush waits for ever once its file-writer thread has died of a full disk (a sweep with
``record: all`` hung there); with the disk (nearly) full the flush gets this long, then fails."""


def _free_bytes(path: Path) -> int:
    """Free bytes on the filesystem holding ``path`` (its folder when it does not exist yet)."""
    st = os.statvfs(path if path.exists() else path.parent)
    return st.f_bavail * st.f_frsize


RESERVE_BYTES = 1024 * 1024
"""Free space a recording's next block must leave: below it the writer stops at once with ENOSPC,
before rerun's own file-writer thread dies of a full disk (after which rerun's calls can hang)."""


def _finalise(rec: rr.RecordingStream, partial: Path, final: Path) -> None:
    """Write the footer, check the bytes reached the disk, and move the finished file into place;
    on a full disk the partial file is deleted and OSError(ENOSPC) raised (``final`` untouched)."""
    timeout = FULL_DISK_FLUSH_TIMEOUT_S if _free_bytes(partial) < FULL_DISK_BYTES else FLUSH_TIMEOUT_S
    try:
        rec.flush(timeout_sec=timeout)  # RuntimeError when rerun's file-writer thread died (a full disk, say)
    finally:
        rec.disconnect()
    if not partial.exists():
        return
    fd = os.open(partial, os.O_RDONLY)
    try:
        os.fsync(fd)
        free = os.fstatvfs(fd)
    finally:
        os.close(fd)
    if free.f_bavail * free.f_frsize < FULL_DISK_BYTES:
        partial.unlink(missing_ok=True)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(final))
    partial.replace(final)


def _finalise_checked(rec: rr.RecordingStream, partial: Path, final: Path) -> None:
    """``_finalise``; a failed flush leaves no partial file, and on a full disk is OSError(ENOSPC)."""
    try:
        _finalise(rec, partial, final)
    except (RuntimeError, TimeoutError):
        full = _free_bytes(partial) < FULL_DISK_BYTES
        partial.unlink(missing_ok=True)
        if full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(final)) from None
        raise


class RrdWriter:
    """An open recording stream bound to its final path; ``close`` is idempotent."""

    def __init__(self, path: str | Path, recording_id: str, blueprint: rrb.Blueprint | None = None) -> None:
        self.path = check_recording_path(path)
        self.partial_path = partial_path(self.path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.unlink(missing_ok=True)
        rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=True)
        rec.set_log_tick_enabled(False)
        rec.set_log_time_enabled(False)
        rec.save(self.partial_path, default_blueprint=blueprint)
        self.stream = rec
        self._finalizer = weakref.finalize(self, _finalise_checked, rec, self.partial_path, self.path)

    @property
    def closed(self) -> bool:
        """True once the file is finalised or dropped."""
        return not self._finalizer.alive

    def close(self) -> Path:
        """Flush, write the footer and rename ``PATH.partial`` to ``PATH``; returns ``PATH``."""
        self._finalizer()
        return self.path

    def check_room(self) -> None:
        """OSError(ENOSPC), with the partial file dropped, when less than RESERVE_BYTES are free."""
        if not self.closed and _free_bytes(self.partial_path) < RESERVE_BYTES:
            self.abort()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self.path))

    def abort(self) -> None:
        """Stop writing and delete the partial file (the recording is not wanted)."""
        if self._finalizer.detach() is not None:
            self.stream.disconnect()
            self.partial_path.unlink(missing_ok=True)
