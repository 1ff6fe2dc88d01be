"""Start-up time of the light commands: wall time of a fresh `python -m sim.cli ...` process.

Median of N runs each (wall, and CPU seconds of the child, steadier on a loaded machine),
beside two baselines from the same run (a bare interpreter, and one that
imports only numpy, pydantic and yaml, which `validate` needs), so a loaded machine shows as a
slower baseline rather than as a regression. Goal (issue 12): validate thesis-env1 <= 0.3 s.

    python scripts/startup_time.py [--runs 9]
"""

from __future__ import annotations

import argparse
import resource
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


def median_times(cmd: list[str], runs: int) -> tuple[float, float]:
    """Median wall and CPU (user + system) seconds of ``runs`` fresh processes running ``cmd``."""
    walls, cpus = [], []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        walls.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    """Print one line per case: median wall and CPU seconds."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=9)
    runs = parser.parse_args().runs
    for label, cmd in CASES.items():
        wall, cpu = median_times(cmd, runs)
        print(f"{label:<32} wall {wall:6.3f} s, cpu {cpu:6.3f} s (medians of {runs})")


if __name__ == "__main__":
    main()
