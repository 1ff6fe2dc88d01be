"""Regenerate requirements.lock: exact versions of everything `pip install -e ".[test]"` and every extra installs.

Results depend on the versions of mujoco, numpy, numba, scipy and ompl (ulps move with them), so
installs go through this lock: `pip install -c requirements.lock -e ".[test]"`. Run this after
changing pyproject's dependencies, then regenerate the result goldens against the new set
(scripts/fixtures/make_result_goldens.py) in the same commit. Needs uv (`pip install uv`).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMAND = [
    "uv", "pip", "compile", "pyproject.toml", "--all-extras",
    "--python-version", "3.11", "--python-platform", "x86_64-manylinux_2_28",
    "--custom-compile-command", "python scripts/lock.py", "-q", "-o", "requirements.lock",
]


def main() -> int:
    """Run uv's compile (extra arguments go to it); ``--help`` says what this does."""
    if {"-h", "--help"} & set(sys.argv[1:]):
        print(__doc__)
        return 0
    if shutil.which("uv") is None:
        print("error: uv not found: pip install uv", file=sys.stderr)
        return 2
    return subprocess.call(COMMAND + sys.argv[1:], cwd=ROOT)


if __name__ == "__main__":
    raise SystemExit(main())
