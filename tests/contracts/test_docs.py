"""The README and docs/commands.md stay true: every command in their ```bash blocks runs, the README's
```python blocks execute, every command has a README example, and the README stays a short page.

Found by scanning, not listed by hand, so sections other people add are covered too: each
line (or ``&&`` segment) of a ```bash block that starts with ``epso-sim`` is run through
``python -m sim.cli`` in a scratch directory. Exit 0 or 1 (a trial that did not succeed) is
fine; exit 2 means the README shows a command the CLI refuses, a traceback means it crashes.
Other lines (installing, the test suite itself, the rerun viewer, a GUI) are not run, and
the few commands too slow for the suite are in ``TOO_LONG`` with the test that runs them.
Trials are cut to ``TRIAL_LIMIT_S`` simulated seconds (the command's own option for it).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
COMMANDS_PAGE = ROOT / "docs" / "commands.md"
RUN_DOCS = (README, COMMANDS_PAGE)
"""Pages whose ```bash examples are run: the README's one example per command and the command page."""
README_MAX_LINES = 250
TRIAL_LIMIT_S = "2"
SHELL_OPERATORS = ("|", ">", ">>", "2>", "<")
TOO_LONG: dict[str, str] = {
    "epso-sim bench": "a minute of timing (tests/sim/bench/test_bench.py runs `bench --quick` and checks its JSON)",
    "epso-sim reproduce": "the whole thesis study (tests/sim/sweep/test_sweep.py runs its dry run)",
    "epso-sim sweep models/sweeps/thesis.yaml --out runs/thesis --workers": "the thesis sweep, hours of trials "
    "(tests/sim/sweep/test_sweep.py and test_sweep_processes.py run small sweeps through the same command)",
    "epso-sim sweep models/sweeps/thesis.yaml --out runs/thesis --resume": "continues that sweep (resume is "
    "tested in tests/sim/sweep/test_sweep_processes.py)",
    "epso-sim sweep models/sweeps/thesis.yaml --out runs/thesis --executor ray": "needs a Ray cluster at HEAD_IP "
    "(tests/sim/sweep/test_sweep_processes.py runs the ray executor on a local Ray)",
    "epso-sim results runs/thesis": "reads the thesis sweep's store, which only the skipped sweep writes "
    "(tests/sim/sweep/test_sweep.py exports a small store)",
    "epso-sim report runs/thesis":
        "reports on that store (tests/sim/report/test_report.py builds reports from test stores)",
}
"""Command prefixes not run here, each with the reason and where it is covered instead."""


def code_blocks(text: str, language: str) -> list[str]:
    """Bodies of the fenced blocks opened with ```<language>."""
    return re.findall(rf"^```{language}[ \t]*\n(.*?)^```", text, flags=re.S | re.M)


def bash_commands(doc: Path) -> list[str]:
    """Every ``epso-sim ...`` command in ``doc``'s ```bash blocks (``&&`` chains split, comments dropped)."""
    out = []
    for block in code_blocks(doc.read_text(encoding="utf-8"), "bash"):
        for line in block.replace("\\\n", " ").splitlines():
            for part in line.split("&&"):
                cmd = part.split(" #", 1)[0].strip()
                if cmd.startswith("epso-sim "):
                    out.append(cmd)
    return out


def readme_commands() -> list[str]:
    """The commands of RUN_DOCS to run, in page order, each once, minus those in ``TOO_LONG``."""
    out: list[str] = []
    for doc in RUN_DOCS:
        out += [c for c in bash_commands(doc) if c not in out and not any(c.startswith(p) for p in TOO_LONG)]
    return out


def test_readme_is_short() -> None:
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines (at most {README_MAX_LINES}: details go to docs/)"


def test_readme_has_an_example_of_every_command() -> None:
    from sim.cli import COMMANDS

    shown = {c.split()[1] for c in bash_commands(README)}
    missing = [name for name in COMMANDS if name not in shown]
    assert not missing, f"README ```bash blocks show no example of {missing}"


def test_readme_shows_commands() -> None:
    cmds = readme_commands()
    assert any(c.startswith("epso-sim trial") for c in cmds) and len(cmds) >= 3, cmds


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A working directory where the project's relative paths (models/, reference/) resolve."""
    d = tmp_path_factory.mktemp("readme")
    for name in ("models", "reference", "scripts", "tests"):
        if (ROOT / name).exists():
            (d / name).symlink_to(ROOT / name)
    return d


@pytest.mark.parametrize("command", readme_commands())
def test_readme_command_runs(command: str, scratch: Path) -> None:
    args = shlex.split(command)[1:]
    for i, token in enumerate(args):  # run the epso-sim stage of a pipe or redirect
        if token in SHELL_OPERATORS:
            args = args[:i]
            break
    if args and args[0] == "trial" and "--time-limit" not in args:
        args += ["--time-limit", TRIAL_LIMIT_S]
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-m", "sim.cli", *args], cwd=scratch, env=env,
                          capture_output=True, text=True, timeout=300)
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert proc.returncode in (0, 1), f"{command!r} exited {proc.returncode}: {proc.stderr[-1500:]}"


@pytest.mark.parametrize("index", range(len(code_blocks(README.read_text(encoding="utf-8"), "python"))))
def test_readme_python_block_runs(index: int, scratch: Path) -> None:
    code = code_blocks(README.read_text(encoding="utf-8"), "python")[index]
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", code], cwd=scratch, env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
