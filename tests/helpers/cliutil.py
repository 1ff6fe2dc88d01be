"""Helpers for tests that drive the real console entry point in a fresh process (issue 23)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

SMALL = {
    "name": "small",
    "world": {"width": 20, "height": 20},
    "robots": [{"name": "r1", "start": [3, 3], "goal": [17, 17]}],
}


def cli(*args: str, timeout: float = 120, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``python -m sim.cli ARGS`` in a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "sim.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def one_error_line(proc: subprocess.CompletedProcess, prefix: str, code: int = 2) -> str:
    """Exit ``code``, exactly one stderr line starting with ``prefix``, no traceback; returns the line."""
    assert proc.returncode == code, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(prefix), proc.stderr[-2000:]
    return lines[0]


def write_yaml(path: Path, value: object) -> Path:
    """Write ``value`` as YAML to ``path``; returns the path."""
    path.write_text(yaml.safe_dump(value, sort_keys=False))
    return path
