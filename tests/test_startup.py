"""Start-up: `--help`, `validate` and `scenarios` import neither mujoco nor scipy (issue 12 item 4).

The import set is asserted, not the timing (the machine is shared and noisy); the timing is
measured by scripts/startup_time.py. A check added to `validate` (e.g. goal reachability)
must stay numpy-only or import scipy lazily on the path that needs it.
"""

import json
import subprocess
import sys

import pytest

HEAVY = ("mujoco", "scipy", "rerun", "matplotlib", "ray", "ompl", "numba", "sim.trial", "sim.scene")

HELP_ONLY_LIGHT = ("numpy", "pydantic", "yaml", "sim.avoidance", "epso.planners", "epso.scenario")
"""`--help` builds every command's parser and nothing else: not even numpy."""

PROBE = """
import contextlib, io, json, sys
from sim.cli import main
code = 0
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main(sys.argv[1:])
    except SystemExit as exc:  # --help exits from argparse
        code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


@pytest.mark.parametrize("argv", [["--help"], ["validate", "thesis-env1"], ["scenarios"]])
def test_light_commands_import_no_heavy_package(argv: list[str]) -> None:
    proc = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["code"] == 0
    heavy_here = HEAVY + (HELP_ONLY_LIGHT if argv == ["--help"] else ())
    heavy = [m for m in report["modules"] if any(m == h or m.startswith(h + ".") for h in heavy_here)]
    assert heavy == [], f"{' '.join(argv)} imports {heavy[:8]}: command modules import heavy packages in run()"
