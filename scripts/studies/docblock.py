"""The generated block of a docs page between two markers: one home for the studies' write and ``--check``.

A study that feeds a page (table_4_2, readings_study) computes its lines, then ``write_or_check``
either splices them between the markers (written atomically) or, with ``--check``, exits 1 when
the page's block differs from the code's lines. ``has_markers`` is checked before any work starts.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def has_markers(doc: Path, begin: str, end: str) -> bool:
    """True when ``doc`` holds both markers; otherwise one ``error:`` line on stderr."""
    text = doc.read_text(encoding="utf-8")
    if begin in text and end in text.partition(begin)[2]:
        return True
    print(f"error: {doc}: no '{begin}' ... '{end}' block", file=sys.stderr)
    return False


def splice(text: str, begin: str, end: str, lines: list[str]) -> str:
    """``text`` with the block between the markers replaced by ``lines``."""
    head, _, rest = text.partition(begin)
    return head + begin + "\n" + "\n".join(lines) + "\n" + end + rest.partition(end)[2]


def write_or_check(doc: Path, begin: str, end: str, lines: list[str], check: bool, what: str) -> int:
    """Exit code of a study: with ``check`` 0 if the page's block is ``lines`` else 1 (printing them);
    without, the block rewritten (partial file, fsync, rename) and the lines printed; 2 without markers."""
    if not has_markers(doc, begin, end):
        return 2
    text = doc.read_text(encoding="utf-8")
    new = splice(text, begin, end, lines)
    if check:
        if new != text:
            print(f"{doc}: {what} differs from the code:\n" + "\n".join(lines))
            return 1
        return 0
    partial = doc.with_name(doc.name + ".partial")
    with partial.open("w", encoding="utf-8") as f:
        f.write(new)
        f.flush()
        os.fsync(f.fileno())
    partial.replace(doc)
    print("\n".join(lines))
    return 0
