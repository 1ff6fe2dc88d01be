"""Start-up: `--help`, `validate` and `scenarios` import neither mujoco nor scipy (issue 12 item 4),
nor other packages their work does not use.

The import set is asserted, not the timing (the machine is shared and noisy); the timing is
measured by scripts/tools/startup_time.py. A check added to `validate` (e.g. goal reachability)
must stay numpy-only or import scipy lazily on the path that needs it.
"""

import json
import os
import subprocess
import sys

import pytest

HEAVY = ("mujoco", "scipy", "rerun", "matplotlib", "ray", "ompl", "numba", "sim.trial", "sim.scene")

HELP_ONLY_LIGHT = ("numpy", "pydantic", "yaml", "sim.avoidance", "epso.planners", "epso.scenario")
"""`--help` builds every command's parser and nothing else: not even numpy."""

NOT_FOR_LIGHT = (
    "numpy.ma",  # np.unique loads it (~15 ms): the reachability check must not call it
    "numpy.random", "sqlite3", "tqdm", "pyarrow", "PIL", "imageio", "epso.coordination", "sim.sweep",
    "sim.report", "sim.bench", "sim.backends", "sim.recording", "sim.avoidance",
)
"""What `validate` and `scenarios` do not need either: each costs start-up time and none does their work."""

PROBE = """
import contextlib, io, json, os, sys
from sim.cli import main
code = 0
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main(sys.argv[1:])
    except SystemExit as exc:  # --help exits from argparse
        code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules),
                  "openblas_timeout": os.environ.get("OPENBLAS_THREAD_TIMEOUT")}))
"""


def probe(argv: list[str], env: dict[str, str] | None = None) -> dict:
    """Run the CLI in a fresh interpreter; its exit code, the modules it imported and the OpenBLAS setting."""
    proc = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


OTHER_COMMANDS = ("sim.cli.trial", "sim.cli.sweep", "sim.cli.plan", "sim.cli.bench")
"""A command imports and builds its own parser only (--help builds them all)."""

NOT_FOR = {
    ("--help",): HELP_ONLY_LIGHT,
    ("validate", "thesis-env1"): ("epso.planners", *OTHER_COMMANDS),  # no planner: block: no parameters to check
    ("scenarios",): ("epso.planners", *OTHER_COMMANDS),
}


@pytest.mark.parametrize("argv", [["--help"], ["validate", "thesis-env1"], ["scenarios"]])
def test_light_commands_import_no_heavy_package(argv: list[str]) -> None:
    report = probe(argv)
    assert report["code"] == 0
    heavy_here = HEAVY + NOT_FOR_LIGHT + NOT_FOR[tuple(argv)]
    heavy = [m for m in report["modules"] if any(m == h or m.startswith(h + ".") for h in heavy_here)]
    assert heavy == [], f"{' '.join(argv)} imports {heavy[:8]}: command modules import heavy packages in run()"


@pytest.mark.parametrize("user_value", [None, "12"])
def test_cli_lets_idle_openblas_threads_sleep_unless_the_user_chose(user_value: str | None) -> None:
    """The CLI sets OPENBLAS_THREAD_TIMEOUT before numpy loads (idle BLAS workers sleep instead of spinning
    ~50 ms of CPU); a value in the user's environment is kept."""
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_THREAD_TIMEOUT"}
    if user_value is not None:
        env["OPENBLAS_THREAD_TIMEOUT"] = user_value
    report = probe(["validate", "thesis-env1"], env)
    assert report["code"] == 0
    assert report["openblas_timeout"] == (user_value or "4")
    assert "numpy" in report["modules"]  # validate does load numpy (after the setting, which is the point)
