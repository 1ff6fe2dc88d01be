"""Hostile and oversized input files (issue 23 items 6, 7, 10): one error line, exit 2, at once.

Each case runs the real CLI in a fresh process with a timeout; before the fix the alias bombs
ran past the timeout (and to gigabytes), the big files parsed for minutes, and the messages
named the wrong thing.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from cliutil import SMALL, cli, one_error_line, write_yaml

HEAD = yaml.safe_dump(SMALL, sort_keys=False)


def alias_bomb(levels: int) -> str:
    """A scenario whose ``description`` is a 9-way alias bomb ``levels`` deep (about 1 KB of text)."""
    lines = ["description:", "  - &b0 [" + ", ".join(["xxxxxxxxx"] * 9) + "]"]
    lines += [f"  - &b{i} [" + ", ".join([f"*b{i - 1}"] * 9) + "]" for i in range(1, levels + 1)]
    return HEAD + "\n".join(lines) + "\n"


@pytest.mark.parametrize("command", [("validate",), ("plan", "--planner", "mpso"),
                                     ("trial", "--planner", "mpso", "--out", "{tmp}/o")])
@pytest.mark.parametrize("levels", [7, 12])
def test_alias_bomb_in_a_legal_key_is_refused_at_once(tmp_path: Path, command: tuple[str, ...], levels: int) -> None:
    f = tmp_path / "bomb.yaml"
    f.write_text(alias_bomb(levels))
    proc = cli(command[0], f, *(a.format(tmp=tmp_path) for a in command[1:]), timeout=60)
    line = one_error_line(proc, f"error: {f}: YAML aliases expand to over")
    assert "alias bomb" in line and not (tmp_path / "o").exists()


def test_alias_bomb_in_a_sweep_dry_run(tmp_path: Path) -> None:
    sweep = tmp_path / "s.yaml"
    blocks = yaml.safe_dump({"name": "s", "blocks": [{"name": "b", "scenarios": ["thesis-env1"], "planners": ["mpso"],
                                                      "seeds": 1}]}, sort_keys=False)
    sweep.write_text(blocks + alias_bomb(12)[len(HEAD):])
    proc = cli("sweep", sweep, "--out", tmp_path / "out", "--dry-run", timeout=60)
    one_error_line(proc, f"error: {sweep}: YAML aliases expand to over")


def test_recursive_anchor_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "rec.yaml"
    f.write_text(HEAD + "description: &a [*a]\n")
    one_error_line(cli("validate", f, timeout=60), f"error: {f}: ")


def test_oversized_file_is_refused_before_parsing(tmp_path: Path) -> None:
    f = tmp_path / "big.yaml"
    with f.open("w") as out:  # 50 MB description: used to parse for 25 s, then was accepted
        out.write(HEAD + "description: ")
        out.write("x" * (50 * 2**20) + "\n")
    line = one_error_line(cli("validate", f, timeout=30), f"error: {f}: scenario file is 50.0 MiB, over the")
    assert "MiB limit" in line


def test_long_string_and_too_many_obstacles_are_refused(tmp_path: Path) -> None:
    f = tmp_path / "desc.yaml"
    f.write_text(HEAD + "description: " + "x" * 200_000 + "\n")
    one_error_line(cli("validate", f, timeout=30), f"error: {f}: line ")
    many = tmp_path / "many.yaml"  # 20,000 obstacles: the cap is checked before any value is built
    many.write_text(HEAD.replace("width: 20", "width: 500").replace("height: 20", "height: 500") + "obstacles:\n"
                    + "".join(f"- {{kind: box, min: [{5 + i % 400}, 5], max: [{5.5 + i % 400}, 6]}}\n"
                              for i in range(20_000)))
    one_error_line(cli("validate", many, timeout=60), f"error: {many}: obstacles: at most 10000 entries (got 20000)")


def test_typo_names_the_unknown_key_and_all_errors_lists_every_problem(tmp_path: Path) -> None:
    f = write_yaml(tmp_path / "typo.yaml", {"name": "t", "world": {"width": 20, "height": 20}, "robotz": []})
    one_error_line(cli("validate", f), f"error: {f}: robotz: unknown key")
    every = cli("validate", "--all-errors", f)
    assert every.returncode == 2 and every.stderr.strip().splitlines() == [
        f"error: {f}: robotz: unknown key (got [])", f"error: {f}: robots: Field required"]


@pytest.mark.parametrize(("content", "message"), [
    (b"", "empty file, expected a YAML mapping"),
    (b"# only a comment\n", "empty file, expected a YAML mapping"),
    (HEAD.encode("utf-16"), "file is UTF-16 or UTF-32 encoded; save it as UTF-8"),
    (HEAD.encode() + b"description: \xff\xfe\n", "not UTF-8 text (byte 0xff at offset"),
])
def test_unreadable_content_is_named(tmp_path: Path, content: bytes, message: str) -> None:
    f = tmp_path / "s.yaml"
    f.write_bytes(content)
    one_error_line(cli("validate", f), f"error: {f}: {message}")


def test_directory_and_symlink_loop_are_named(tmp_path: Path) -> None:
    (tmp_path / "d.yaml").mkdir()
    one_error_line(cli("validate", tmp_path / "d.yaml"), f"error: {tmp_path / 'd.yaml'}: is a directory")
    (tmp_path / "a.yaml").symlink_to(tmp_path / "b.yaml")
    (tmp_path / "b.yaml").symlink_to(tmp_path / "a.yaml")
    one_error_line(cli("validate", tmp_path / "a.yaml"), f"error: {tmp_path / 'a.yaml'}: symbolic link loop")
    one_error_line(cli("validate", tmp_path / "none.yaml"), f"error: {tmp_path / 'none.yaml'}: scenario file not found")
