"""The ``epso-sim`` command line: parse, call library functions, print, map errors to exit codes.

Owns argument parsing and exit codes only; the work lives in ``epso`` and ``sim``. May import
anything, but command modules import heavy packages (mujoco, scipy, ray, matplotlib) inside
``run`` so ``--help``, ``validate`` and ``scenarios`` start fast.

Exit codes: 0 done, 1 a trial that did not succeed (or a plan that does not reach its goal),
2 bad input (one ``error: ...`` line on stderr), 1 also for a full disk (one line; partial files
removed, finished outputs kept), 130 interrupted (SIGINT), 143 terminated
(SIGTERM, handled like SIGINT: recordings are finalised), 141 stdout closed early (``| head``).

Adding a command = one module with ``register(sub)`` and ``run(args)`` plus its name in ``COMMANDS``
(registered in ``COMMAND_MODULES``, the command registry).
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from typing import Any

# numpy's OpenBLAS starts its worker threads at import, and an idle worker busy-waits 2**28 cycles (its
# default) before it sleeps: ~50 ms of CPU in a process that does no big matrix work (validate, scenarios).
# 2**4 (the smallest it takes): idle workers sleep at once and are woken when a BLAS call needs them.
# Results do not change (only how idle threads wait); a value the user set wins.
os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", "4")

from epso import __version__
from epso.errors import InputError
from epso.registry import Registry
from sim.cli.args import EXIT_BAD_INPUT, EXIT_BROKEN_PIPE, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_TERMINATED, InputParser

COMMANDS = ["scenarios", "validate", "plan", "scene", "render", "trial", "generate", "sweep", "results", "reproduce",
            "report", "bench", "export", "import"]  # fmt: skip
"""The commands in --help order; each is the module ``sim.cli.<name>`` with ``register(sub)`` and ``run(args)``."""
COMMAND_MODULES: Registry[Any] = Registry("command")
"""The command registry: each name a lazy ``"sim.cli.<name>:"`` entry, imported only when that command is built."""
MODULES = {"import": "import_cmd"}
"""Commands whose module is not named after them (``import`` is a Python keyword)."""
for _name in COMMANDS:
    COMMAND_MODULES.register(_name, f"sim.cli.{MODULES.get(_name, _name)}:")


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so every ``finally`` (recordings, temp files) runs the same way."""


def build_parser(only: str | None = None) -> InputParser:
    """The top-level parser with every registered command, or with ``only`` when that names one: the
    command being run parses alike, and the CLI starts without importing and building the other eleven."""
    parser = InputParser(
        prog="epso-sim",
        description="MuJoCo testbed for multi-robot path planners (MPSO, EPSO, epso-safe).",
    )
    parser.add_argument("--version", action="version", version=f"epso-sim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=InputParser)
    for name in [only] if only in COMMAND_MODULES else COMMAND_MODULES.names():
        COMMAND_MODULES.get(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit code (the console script passes it to sys.exit)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv else None)
    try:
        with _sigterm_as_interrupt():
            args = parser.parse_args(argv)
            if not getattr(args, "func", None):
                parser.print_help()
                return EXIT_BAD_INPUT
            code = int(args.func(args))
            sys.stdout.flush()  # a closed pipe shows here, not as a traceback at exit
            return code
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Terminated:
        print("error: terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as exc:  # only a full disk is handled here: everything else is re-raised
        if not _disk_full(exc):
            raise
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"error: no space left on device{where}; finished outputs are kept, partial files removed",
              file=sys.stderr)
        return EXIT_FAILURE


def _disk_full(exc: BaseException) -> bool:
    """An OSError with ENOSPC, or SQLite's "database or disk is full" (sqlite3 is not imported for this:
    light commands stay light)."""
    sqlite = sys.modules.get("sqlite3")
    if sqlite is not None and isinstance(exc, sqlite.OperationalError):
        return "disk is full" in str(exc)
    return isinstance(exc, OSError) and exc.errno == errno.ENOSPC


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """While the command runs, SIGTERM raises Terminated (main thread only; restored afterwards)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise Terminated("SIGTERM")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush does not complain about the pipe."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
