"""Docs drift (issue 23 item 19), by class rather than by line: every command has a section in
docs/commands.md with a synopsis heading and a ```bash example, synopsis headings mark optional
flags as optional, version numbers in docs/ match what installs, dry-run examples match a real dry run,
and every ``epso-sim trial`` example in docs/ writes its result (``--out``)."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
COMMANDS_PAGE = ROOT / "docs" / "commands.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))


def _unbracketed(text: str) -> str:
    """``text`` with every [...] (nested too) removed: what a synopsis shows as required."""
    while True:
        stripped = re.sub(r"\[[^\[\]]*\]", "", text)
        if stripped == text:
            return text
        text = stripped


def _subparser(command: str) -> argparse.ArgumentParser:
    from sim.cli import build_parser

    parser = build_parser(command)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def synopses() -> list[str]:
    """Every ``### `epso-sim ...``` synopsis heading of the command page and the README."""
    return [s for doc in (COMMANDS_PAGE, README)
            for s in re.findall(r"^### `epso-sim (.+)`$", doc.read_text(encoding="utf-8"), flags=re.M)]


def test_every_command_has_a_section_with_synopsis_and_example() -> None:
    from sim.cli import COMMANDS

    text = COMMANDS_PAGE.read_text(encoding="utf-8")
    sections = re.split(r"^(?=#{2,3} )", text, flags=re.M)
    bad = []
    for name in COMMANDS:
        mine = [s for s in sections if re.match(rf"### `epso-sim {name}(?: .*)?`\n", s)]
        examples = [b for s in mine for b in re.findall(r"^```bash\n(.*?)^```", s, flags=re.S | re.M)
                    if re.search(rf"^epso-sim {name}\b", b, flags=re.M)]
        if len(mine) != 1 or not examples:
            bad.append(f"{name}: {len(mine)} synopsis sections, {len(examples)} ```bash examples running it")
    assert not bad, "docs/commands.md needs one section per command with a runnable example:\n" + "\n".join(bad)


@pytest.mark.parametrize("synopsis", synopses())
def test_readme_synopsis_marks_exactly_the_required_flags(synopsis: str) -> None:
    command = synopsis.split()[0]
    options = {s: a for a in _subparser(command)._actions for s in a.option_strings}
    shown = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", synopsis))
    assert shown <= set(options), f"{command}: synopsis names unknown flags {shown - set(options)}"
    bare = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", _unbracketed(synopsis)))
    wrong = sorted(f for f in bare if not options[f].required)
    assert not wrong, f"{command}: synopsis shows optional {wrong} as required (wrap them in [...])"
    required = {a.option_strings[0] for a in options.values() if a.required}
    missing = [f for f in required if not set(options[f].option_strings) & bare]
    assert not missing, f"{command}: required {missing} shown as optional or not shown"


@pytest.mark.parametrize("doc", DOCS + [README], ids=lambda p: p.name)
def test_package_versions_named_in_docs_are_the_installed_ones(doc: Path) -> None:
    for package, named in re.findall(r"\b(rerun-sdk|mujoco|numba|ompl) (\d+\.\d+)\b", doc.read_text()):
        installed = ".".join(version(package).split(".")[:2])
        assert named == installed, f"{doc.name}: names {package} {named}, {installed} installs"


def dry_run_examples() -> list[tuple[Path, str, str]]:
    out = []
    for doc in DOCS + [README]:
        for block in re.findall(r"^```\n(sweep \S+: \d+ trials in .*?)^```", doc.read_text(), flags=re.S | re.M):
            source = re.match(r"sweep \S+: \d+ trials in \d+ block\(s\) \((.+?)\)", block).group(1)
            out.append((doc, source, block))
    return out


@pytest.mark.parametrize(("doc", "source", "block"), dry_run_examples(), ids=lambda v: getattr(v, "name", None))
def test_dry_run_examples_match_a_real_dry_run(doc: Path, source: str, block: str, tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "sim.cli", "sweep", source, "--out", str(tmp_path / "o"),
                           "--dry-run"], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    real = {ln.split()[0]: ln for ln in proc.stdout.splitlines() if " trials" in ln}
    for line in block.splitlines():
        if " trials" in line and not line.startswith("  ..."):
            key = line.split()[0]
            shown, said = (re.sub(r"\s+", " ", text.split("planners")[0]) for text in (line, real[key]))
            assert shown == said, f"{doc.name}: {line.strip()!r} but the dry run says {real[key].strip()!r}"


def test_trial_examples_in_docs_write_their_result() -> None:
    bad = []
    for doc in DOCS:
        for block in re.findall(r"^```bash\n(.*?)^```", doc.read_text(), flags=re.S | re.M):
            for line in block.replace("\\\n", " ").splitlines():
                cmd = line.split(" #", 1)[0].strip()
                if cmd.startswith("epso-sim trial ") and "--out" not in cmd and "--help" not in cmd:
                    bad.append(f"{doc.name}: {cmd}")
    assert not bad, "trial examples that write nothing (add --out DIR):\n" + "\n".join(bad)


def test_scripts_readme_lists_every_script_and_every_named_script_exists() -> None:
    """scripts/README.md names every script under scripts/ (and no other); every ``scripts/...py`` path
    the docs, the README, the tests and the scripts name is a file (moves keep the pointers current)."""
    scripts = ROOT / "scripts"
    have = sorted(p.name for p in scripts.rglob("*.py"))
    listed = sorted(set(re.findall(r"`([a-z_0-9]+\.py)", (scripts / "README.md").read_text())))
    assert listed == have
    pages = [README, *DOCS, *sorted((ROOT / "tests").rglob("*.py")), *sorted(scripts.rglob("*.py"))]
    missing = {(p.relative_to(ROOT).as_posix(), m) for p in pages
               for m in re.findall(r"scripts/[a-z_0-9/]+\.py", p.read_text(encoding="utf-8"))
               if not (ROOT / m).is_file()}
    assert not missing, sorted(missing)
