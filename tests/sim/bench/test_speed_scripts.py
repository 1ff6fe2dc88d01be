"""The speed scripts (bench_compare, profile_tick) answer bad input with one error line and exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("args, line", [
    (["bench_compare.py", "no-such-rev"], "error: no-such-rev: before: not a commit of this repository"),
    (["bench_compare.py", "HEAD", "--rounds", "0"], "error: --rounds: must be at least 1 (got 0)"),
    (["profile_tick.py", "--robots", "17"],
     "error: --robots: must be between 1 and 16, the robots of crossing-16 (got 17)"),
    (["profile_tick.py", "--scenario", "no-such-map"],
     "error: no-such-map: no such scenario file or built-in scenario"),
])
def test_bad_input_is_one_line_and_exit_2(args: list[str], line: str) -> None:
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "tools" / args[0]), *args[1:]], capture_output=True,
                       text=True, cwd=ROOT,
                       env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT), "HOME": str(Path.home())})
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().startswith(line) and len(p.stderr.strip().splitlines()) == 1, p.stderr
