"""Start-up time of the light commands: CPU seconds of a fresh `python -m sim.cli ...` process.

Measured with the bench's process timer (``sim.bench.speed.child_seconds``: median user + system CPU
of N fresh processes, the figure issue 12's goal is stated in: validate thesis-env1 <= 0.3 s), beside
baselines from the same run (a bare interpreter; one that imports only numpy, pydantic and yaml, which
`validate` needs), so a loaded machine shows as slower baselines rather than as a regression.

With PYTHONDONTWRITEBYTECODE set and no ``__pycache__`` yet, every process compiles the project's own
sources again (~25 ms of validate's ~40 modules); the script says so when it is set.

    python scripts/tools/startup_time.py [--runs 9]
"""

from __future__ import annotations

import argparse
import os

from sim.bench.speed import child_seconds

CASES = {
    "python -c pass": ("-c", "pass"),
    "import numpy": ("-c", "import numpy"),
    "import numpy, pydantic, yaml": ("-c", "import numpy, pydantic, yaml"),
    "epso-sim --help": ("-m", "sim.cli", "--help"),
    "epso-sim scenarios": ("-m", "sim.cli", "scenarios"),
    "epso-sim validate thesis-env1": ("-m", "sim.cli", "validate", "thesis-env1"),
}


def main() -> None:
    """Print one line per case: median CPU seconds of ``--runs`` fresh processes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=9)
    runs = parser.parse_args().runs
    if os.environ.get("PYTHONDONTWRITEBYTECODE"):
        print("note: PYTHONDONTWRITEBYTECODE is set: project modules without a __pycache__ are compiled in each run")
    for label, args in CASES.items():
        print(f"{label:<32} cpu {child_seconds(args, runs):6.3f} s (median of {runs})")


if __name__ == "__main__":
    main()
