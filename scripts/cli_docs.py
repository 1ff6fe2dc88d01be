"""Write docs/cli.md, the full command reference, from the argparse parsers themselves.

    python scripts/cli_docs.py [--check]

Each command's section is exactly its ``--help`` (at a fixed width of 100 columns), so the
reference cannot drift from the code; tests/contracts/test_cli_docs.py fails when docs/cli.md is not
what this script writes. ``--check`` writes nothing and exits 1 when the file is stale.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI_MD = ROOT / "docs" / "cli.md"
WIDTH = "100"
HEADER = """# Command reference

Generated from the argparse parsers by `python scripts/cli_docs.py`; do not edit by hand (a test
checks that this page is current). The README shows one example per command; the pages of docs/
explain what the commands do.
"""


def help_text(argv: list[str]) -> str:
    """What ``epso-sim ARGV --help`` prints, at WIDTH columns."""
    from sim.cli import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
            build_parser(argv[0] if argv else None).parse_args([*argv, "--help"])
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return out.getvalue().rstrip() + "\n"


def render() -> str:
    """The whole of docs/cli.md."""
    from sim.cli import COMMAND_MODULES

    parts = [HEADER, "## epso-sim\n", "```text\n" + help_text([]) + "```\n"]
    for name in COMMAND_MODULES.names():
        parts += [f"## epso-sim {name}\n", "```text\n" + help_text([name]) + "```\n"]
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 when stale")
    args = ap.parse_args(argv)
    text = render()
    current = CLI_MD.read_text(encoding="utf-8") if CLI_MD.is_file() else ""
    if args.check:
        print("docs/cli.md is current" if current == text else "docs/cli.md is stale: run python scripts/cli_docs.py")
        return 0 if current == text else 1
    if current != text:
        tmp = CLI_MD.with_suffix(".md.partial")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(CLI_MD)
    print(f"wrote {CLI_MD.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    raise SystemExit(main())
