"""The local executor's forkserver, in a module that imports only the standard library: a command can
start it (``start_forkserver_soon``) before it imports the trial stack and expands its sweep.

The forkserver imports PRELOAD (sim.sweep.preload: the trial stack, warmed by a one-second trial)
once, before it forks any worker, and dies with the driver (DRIVER_ENV, ``die_with_parent``).
"""

from __future__ import annotations

import multiprocessing
import os
import signal

PRELOAD = ["sim.sweep.preload"]
"""Modules the forkserver imports once, before it forks any worker (sim.sweep.preload warms the trial stack)."""
DRIVER_ENV = "EPSO_SIM_SWEEP_DRIVER"
"""Environment variable holding the driver's pid: the forkserver (the driver's child) dies with it."""
_PR_SET_PDEATHSIG = 1


def die_with_parent(expected_parent: int | None = None) -> None:
    """Ask Linux to SIGKILL this process when its parent exits (PR_SET_PDEATHSIG); exit now if the
    parent is already gone. Elsewhere (no prctl) this does nothing."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if expected_parent is not None and os.getppid() != expected_parent:
        os._exit(1)  # the parent died before the request took effect


def pool_context() -> multiprocessing.context.BaseContext:
    """forkserver with the trial stack preloaded (fork where forkserver does not exist)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
        return ctx
    return multiprocessing.get_context("spawn")


def _ready() -> None:
    """A child that does nothing: forking it proves the forkserver has finished its preload."""


def forkserver_pid() -> int:
    """The running forkserver's pid (a worker's parent), or 0 when there is none (spawn)."""
    from multiprocessing import forkserver

    return int(getattr(forkserver._forkserver, "_forkserver_pid", None) or 0)


def start_forkserver() -> None:
    """Start the forkserver (importing PRELOAD) now rather than at the first trial, and wait until
    its preload is done (it runs asynchronously; otherwise the first workers wait for it)."""
    ctx = pool_context()
    os.environ[DRIVER_ENV] = str(os.getpid())  # read by sim.sweep.preload in the forkserver
    if ctx.get_start_method() == "forkserver":
        child = ctx.Process(target=_ready)
        child.start()
        child.join()


def start_forkserver_soon() -> None:
    """Launch the forkserver and return at once, for a command to call before it loads and expands its
    sweep: the forkserver's imports and warm-up trial (a few seconds of one core) then run beside the
    driver's own imports instead of after them; ``start_forkserver`` later waits only for what is left.
    Called from the main thread: PR_SET_PDEATHSIG fires when the creating *thread* exits, so a forkserver
    launched from a short-lived thread would be killed with it."""
    from multiprocessing import forkserver

    ctx = pool_context()
    os.environ[DRIVER_ENV] = str(os.getpid())  # read by sim.sweep.preload in the forkserver
    if ctx.get_start_method() == "forkserver":
        forkserver.ensure_running()
