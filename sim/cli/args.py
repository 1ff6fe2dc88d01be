"""Argument helpers every command shares: exit codes, the scenario argument, ``--param``, seeds,
planner lists and output-path checks (run before any planning or simulation).

Written once here so each command module only declares what it needs. Imports only the standard
library and ``epso.errors`` at module level (this module is loaded for ``--help``).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterable
from pathlib import Path

from epso.errors import InputError, ParameterError

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # SIGINT (Ctrl-C): 128 + 2
EXIT_TERMINATED = 143  # SIGTERM (batch schedulers): 128 + 15
EXIT_BROKEN_PIPE = 141  # stdout closed early (`| head`): 128 + SIGPIPE, as a killed pipe stage reports

SEED_MAX = 2**63 - 1  # numpy takes any non-negative int; rerun stores the seed as an int64 property
IMAGE_SUFFIXES = (".png",)  # the one image rule for `plan --plot` and `render`


class InputParser(argparse.ArgumentParser):
    """argparse that raises InputError instead of printing usage and exiting on bad arguments; a value
    outside an option's ``choices`` gets the registries' wording (``--format: must be one of csv, json
    (got 'x')``), not argparse's ``invalid choice`` sentence."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(f"{self.prog}: {message}")

    def _check_value(self, action: argparse.Action, value: object) -> None:
        """argparse's hook for closed sets (options, positionals and the command name alike)."""
        if action.choices is not None and value not in action.choices:
            from epso.registry import unknown_name

            raise unknown_name(option_name(action), value, action.choices)


def option_name(action: argparse.Action) -> str:
    """How errors name an argument: its flags (``-o/--out``), or a positional's name (``format``)."""
    return "/".join(action.option_strings) or str(action.dest)


PLANNERS_HELP = (
    "a registered planner: mpso, epso (the thesis' own), mpso-tuned, epso-safe (ours), an OMPL "
    "baseline: rrt-star, bit-star, prm-star, rrt-connect, or a grid MAPF planner (docs/mapf.md): "
    "mapf-prioritized, mapf-pibt, mapf-lacam"
)
"""--planner help, written once (a literal: listing the registry would import the planners for --help)."""


def add_scenario(p: argparse.ArgumentParser) -> None:
    """The positional scenario argument: a YAML path or a built-in name."""
    p.add_argument("scenario", help="scenario YAML path or built-in name")


def add_params(p: argparse.ArgumentParser, what: str = "a planner parameter") -> None:
    """A repeatable ``--param KEY=VALUE``; read it back with ``parse_params``."""
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help=f"override {what} (repeatable)")


def parse_params(items: Iterable[str]) -> dict[str, object]:
    """``KEY=VALUE`` strings to a dict; values are read as safe YAML scalars (``3``, ``0.5``, ``true``).

    Numbers YAML 1.1 leaves as strings (``1e3``) are read as numbers, so ``swarm_size=1e3`` is 1000.
    """
    import math

    import yaml

    overrides: dict[str, object] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--param: expected KEY=VALUE (got {item!r})")
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            raise InputError(f"--param: {key.strip()}: cannot read value {value!r}") from None
        if isinstance(parsed, str):
            try:
                number = float(parsed)
            except ValueError:
                number = math.nan
            parsed = number if math.isfinite(number) else parsed
        overrides[key.strip()] = parsed
    return overrides


def seed_value(text: str) -> int:
    """An argparse type: an integer seed in [0, SEED_MAX]."""
    try:
        seed = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed, got {text!r}") from None
    if not 0 <= seed <= SEED_MAX:
        raise argparse.ArgumentTypeError(f"seed must be in [0, 2**63 - 1], got {text}")
    return seed


def add_seed(p: argparse.ArgumentParser, default: int | None = 0, help: str | None = None) -> None:
    """``--seed`` bounded to what numpy and rerun accept."""
    p.add_argument("--seed", type=seed_value, default=default, help=help or f"random seed (default {default})")


def positive_float(text: str) -> float:
    """An argparse type: a finite float > 0 (``--timestep 0`` is refused, not defaulted)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return value


TIMESTEP_HELP = "MuJoCo step in seconds, 0.0001 to 0.005"
"""--timestep help (a literal: sim.scene.build MIN/MAX_TIMESTEP import mujoco; tests compare the two)."""
IMAGE_SIDE_HELP = "pixels, 16 to 4096"
"""--width/--height help (a literal of sim.viz.renderer.MAX_SIDE; tests compare the two)."""


def timestep_seconds(text: str) -> float:
    """An argparse type: a physics step within sim.scene's [MIN_TIMESTEP, MAX_TIMESTEP]."""
    value = positive_float(text)
    from sim.scene.build import MAX_TIMESTEP, MIN_TIMESTEP

    if not MIN_TIMESTEP <= value <= MAX_TIMESTEP:
        raise argparse.ArgumentTypeError(f"must be between {MIN_TIMESTEP:g} and {MAX_TIMESTEP:g} s, got {text}")
    return value


def image_side(text: str) -> int:
    """An argparse type: an image side within sim.viz.renderer.s 16 .. MAX_SIDE pixels."""
    value = positive_int(text)
    from sim.viz.renderer import MAX_SIDE

    if not 16 <= value <= MAX_SIDE:
        raise argparse.ArgumentTypeError(f"must be between 16 and {MAX_SIDE} pixels, got {text}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1 (image sizes, counts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def planner_list(text: str, flag: str = "--planner") -> list[str]:
    """A comma list of distinct, non-empty planner names (``mpso,,epso`` is refused)."""
    names = [name.strip() for name in text.split(",")]
    if not text.strip() or any(not n for n in names):
        raise ParameterError(f"{flag}: empty planner name in {text!r}")
    if len(set(names)) != len(names):
        raise ParameterError(f"{flag}: planner named twice in {text!r}")
    return names


def check_output_file(path: str | Path, flag: str, suffixes: tuple[str, ...] | None = None) -> Path:
    """Fail now, not after the work, if ``path`` cannot be written as a file (parent made if needed)."""
    p = Path(path)
    _check_link(p, flag)
    if suffixes and p.suffix.lower() not in suffixes:
        raise InputError(f"{flag}: {p}: must end in {' or '.join(suffixes)}")
    if p.is_dir():
        raise InputError(f"{flag}: {p}: is a directory, expected a file path")
    _check_writable_dir(p.parent, flag, p)
    if p.exists() and not os.access(p, os.W_OK):
        why = "read-only file system" if os.statvfs(p).f_flag & os.ST_RDONLY else "permission denied"
        raise InputError(f"{flag}: {p}: cannot write ({why})")
    return p


def check_output_dir(path: str | Path, flag: str) -> Path:
    """Fail now if ``path`` cannot be used as an output directory (made later if missing)."""
    p = Path(path)
    _check_link(p, flag)
    if p.exists() and not p.is_dir():
        raise InputError(f"{flag}: {p}: exists and is not a directory")
    _check_writable_dir(p, flag, p)
    return p


def _check_link(p: Path, flag: str) -> None:
    """A symbolic link that leads nowhere (a loop, or a missing target) is named, not a traceback later."""
    if os.path.lexists(p) and not os.path.exists(p):
        try:
            os.stat(p)
        except OSError as exc:
            import errno

            what = "a symbolic link loop" if exc.errno == errno.ELOOP else "a symbolic link to nothing"
            raise InputError(f"{flag}: {p}: is {what}") from None


def _check_writable_dir(d: Path, flag: str, shown: Path) -> None:
    """The nearest existing ancestor of ``d`` must be a writable directory (so ``d`` can be made)."""
    probe = d.absolute()
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"{flag}: {shown}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        why = "read-only file system" if os.statvfs(probe).f_flag & os.ST_RDONLY else "permission denied"
        raise InputError(f"{flag}: {shown}: cannot write in {probe} ({why})")


def warn_first_run() -> None:
    """Say on stderr that the per-tick kernels are about to compile, when this install has not yet (first_run)."""
    from sim.cli.first_run import FIRST_RUN_NOTE, kernels_cached

    if not kernels_cached():
        print(FIRST_RUN_NOTE, file=sys.stderr, flush=True)
