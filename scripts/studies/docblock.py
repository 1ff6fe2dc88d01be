"""The generated block of a docs page between two markers: one home for the studies' write and ``--check``.

A study that feeds a page (table_4_2, readings_study) computes its lines, then ``write_or_check``
either splices them between the markers (written atomically) or, with ``--check``, exits 1 when
the page's block differs from the code's lines. ``has_markers`` is checked before any work starts.
A study whose run may cover only some rows (``--only``, ``--cases``, a subset of maps) or whose
rows hold a measured time uses ``write_or_check_rows``: rows are matched by a key, a ``same``
rule may skip the measured cells, and a partial run checks (or rewrites) just the rows it made.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from pathlib import Path


def add_doc_flags(ap: argparse.ArgumentParser, page: str, note: str = "") -> None:
    """``--write`` or ``--check`` (not both) for a study that prints its rows unless asked to touch ``page``."""
    doc = ap.add_mutually_exclusive_group()
    doc.add_argument("--write", action="store_true", help=f"rewrite the rows made in {page}")
    doc.add_argument("--check", action="store_true", help=f"fail if {page}'s rows differ{note}")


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


def block_lines(doc: Path, begin: str, end: str) -> list[str]:
    """The lines between the markers of ``doc`` (call ``has_markers`` first)."""
    inner = doc.read_text(encoding="utf-8").partition(begin)[2].partition(end)[0].strip("\n")
    return inner.split("\n") if inner else []


def cells(line: str) -> list[str]:
    """The cells of one markdown table row, stripped."""
    return [c.strip() for c in line.strip().strip("|").split("|")]


def same_but(columns: tuple[int, ...]) -> Callable[[str, str], bool]:
    """A ``same`` rule for table rows: equal in every cell but ``columns`` (measured times)."""
    def same(a: str, b: str) -> bool:
        x, y = cells(a), cells(b)
        return len(x) == len(y) and all(p == q for i, (p, q) in enumerate(zip(x, y, strict=True))
                                        if i not in columns)
    return same


def _row_problems(page: list[str], rows: list[str], key: Callable[[str], str],
                  same: Callable[[str, str], bool], complete: bool) -> list[str]:
    """What differs between the page's rows and the code's, one entry a row."""
    by_key = {key(r): r for r in page}
    out = []
    for r in rows:
        old = by_key.get(key(r))
        if old is None:
            out.append(f"{key(r)}: not on the page; the code gives\n  {r}")
        elif not same(old, r):
            out.append(f"{key(r)}: the page has\n  {old}\nthe code gives\n  {r}")
    if complete:
        made = {key(r) for r in rows}
        out += [f"{key(r)}: on the page, not made by the code" for r in page if key(r) not in made]
    return out


def write_or_check_rows(doc: Path, begin: str, end: str, head: list[str], rows: list[str], check: bool,
                        what: str, *, key: Callable[[str], str], same: Callable[[str, str], bool] | None = None,
                        complete: bool = True) -> int:
    """``write_or_check`` for a block of ``head`` lines, then one line per row named by ``key``.

    ``complete``: the run made every row (a full check also refuses rows the code no longer makes).
    Check: 0 when the head is the page's and every row made is ``same`` as the page's row of its
    key, else 1 listing the differences. Write: the page's other rows are kept when the head is
    the page's (the rows made replace theirs in place, new ones follow), else the block is the run's.
    """
    if not has_markers(doc, begin, end):
        return 2
    old = block_lines(doc, begin, end)
    old_head, old_rows = old[:len(head)], old[len(head):]
    if check:
        problems = [] if old_head == head else ["the head differs; the code gives\n  " + "\n  ".join(head)]
        problems += _row_problems(old_rows, rows, key, same or str.__eq__, complete)
        if problems:
            print(f"{doc}: {what} differs from the code ({len(problems)} difference(s)):\n" + "\n".join(problems))
            return 1
        print(f"{doc}: {what}: the {len(rows)} row(s) made agree with the page ({len(old_rows)} rows)")
        return 0
    if old_head == head and not complete:
        made = {key(r): r for r in rows}
        kept = [made.pop(key(r), r) for r in old_rows]
        rows = kept + [r for r in rows if key(r) in made]
    return write_or_check(doc, begin, end, head + rows, False, what)
