"""What recordings are called: application and recording ids, entity-path parts, file paths."""

from __future__ import annotations

import re
from pathlib import Path

from epso.errors import ParameterError

APPLICATION_ID = "epso-sim"
PARTIAL_SUFFIX = ".partial"
"""A recording is written to ``PATH.partial`` and renamed to ``PATH`` once finalised."""


def trial_recording_id(scenario: str, planner: str, seed: int) -> str:
    """Recording id of a trial: the same scenario, planner and seed give the same id."""
    return f"{scenario}-{planner}-seed{int(seed)}"


def entity_name(name: str) -> str:
    """A name usable as one entity-path part (robot and metric names are already like this)."""
    return re.sub(r"[^A-Za-z0-9_\-]", "_", str(name)) or "_"


def check_recording_path(path: str | Path) -> Path:
    """The .rrd path as a Path; anything else is an InputError naming the value."""
    p = Path(path)
    if p.suffix != ".rrd":
        raise ParameterError(f"--record: recording path must end in .rrd, got {str(path)!r}")
    if p.exists() and p.is_dir():
        raise ParameterError(f"--record: {str(path)!r} is a directory, expected a .rrd file path")
    return p


def partial_path(path: Path) -> Path:
    """Where the recording of ``path`` is written until it is finalised."""
    return path.with_name(path.name + PARTIAL_SUFFIX)
