"""Start-up time of the light commands: wall time of a fresh `python -m sim.cli ...` process.

Median of N runs each, beside two baselines from the same run (a bare interpreter, and one that
imports only numpy, pydantic and yaml, which `validate` needs), so a loaded machine shows as a
slower baseline rather than as a regression. Goal (issue 12): validate thesis-env1 <= 0.3 s.

    python scripts/startup_time.py [--runs 9]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

CASES = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "import numpy, pydantic, yaml": [sys.executable, "-c", "import numpy, pydantic, yaml"],
    "epso-sim --help": [sys.executable, "-m", "sim.cli", "--help"],
    "epso-sim scenarios": [sys.executable, "-m", "sim.cli", "scenarios"],
    "epso-sim validate thesis-env1": [sys.executable, "-m", "sim.cli", "validate", "thesis-env1"],
}


def median_wall(cmd: list[str], runs: int) -> float:
    """Median wall seconds of ``runs`` fresh processes running ``cmd`` (output discarded)."""
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    """Print one line per case: median wall seconds."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=9)
    runs = parser.parse_args().runs
    for label, cmd in CASES.items():
        print(f"{label:<32} {median_wall(cmd, runs):6.3f} s (median of {runs})")


if __name__ == "__main__":
    main()
