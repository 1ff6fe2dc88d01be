"""A damaged or read-only results store (issue 23 item 4): every reader and --resume says "results
store is damaged" in one line and exits 2, readers never change a byte of the store, and a store
on read-only media can still be exported and reported elsewhere. Real stores from a real sweep."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from cliutil import cli, one_error_line
from sweeputil import block, write_sweep


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A finished 4-trial sweep (its folder, and the sweep file)."""
    tmp = tmp_path_factory.mktemp("store")
    sweep = write_sweep(tmp, block(seeds=4))
    proc = cli("sweep", sweep, "--out", tmp / "out", "--workers", "1", timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert not list((tmp / "out").glob("results.sqlite-*"))  # closed cleanly: the store is one file
    return tmp / "out", sweep


def _damage(data: bytes, how: str) -> bytes:
    """The store's bytes truncated, with a garbled header, zeroed, headerless, or garbage mid-file."""
    n = len(data)
    if how == "truncated":
        return data[: n // 2]
    if how == "garbled":
        return bytes(b ^ 0x5A for b in data[:100]) + data[100:]
    if how == "zeroed":
        return bytes(n)
    if how == "headerless":
        return data[100:]
    page = 4096  # garbage over the second page onwards: the header is intact, the tables are not
    return data[:page] + bytes((i * 7919) % 251 for i in range(n - page))


@pytest.mark.parametrize("how", ["truncated", "garbled", "zeroed", "headerless", "mid-file", "empty"])
def test_a_damaged_store_is_one_line_and_never_modified(store: tuple[Path, Path], tmp_path: Path, how: str) -> None:
    good, sweep = store
    d = tmp_path / "out"
    d.mkdir()
    data = (good / "results.sqlite").read_bytes()
    (d / "results.sqlite").write_bytes(b"" if how == "empty" else _damage(data, how))
    before = hashlib.sha256((d / "results.sqlite").read_bytes()).hexdigest()
    prefix = f"error: {d / 'results.sqlite'}: results store is damaged"
    one_error_line(cli("results", d, "-o", tmp_path / "t.csv"), prefix)
    one_error_line(cli("sweep", sweep, "--out", d, "--resume", "--workers", "1", timeout=300), prefix)
    one_error_line(cli("report", d, "--no-figures"), prefix)
    assert hashlib.sha256((d / "results.sqlite").read_bytes()).hexdigest() == before
    assert sorted(p.name for p in d.iterdir()) == ["results.sqlite"]  # no -wal, -shm, report or lock left
    assert not (tmp_path / "t.csv").exists()


def test_a_store_on_read_only_media_is_exported_and_reported(store: tuple[Path, Path], tmp_path: Path) -> None:
    good, _ = store
    media = tmp_path / "media"
    media.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(media)]).returncode != 0:
        pytest.skip("needs root to mount a tmpfs")
    try:
        shutil.copy(good / "results.sqlite", media / "results.sqlite")
        subprocess.run(["mount", "-o", "remount,ro", str(media)], check=True)
        assert not os.access(media, os.W_OK)
        export = cli("results", media, "-o", tmp_path / "t.csv")
        assert export.returncode == 0 and "wrote 8 rows" in export.stdout, export.stderr
        report = cli("report", media, "--no-figures", "--out", tmp_path / "rep")
        assert report.returncode == 0, report.stderr
        assert (tmp_path / "rep" / "report.md").read_text().count("tiny") >= 1
        one_error_line(cli("report", media, "--no-figures"), "error: DIR: ")  # its own folder: read-only, said so
    finally:
        subprocess.run(["umount", str(media)], check=True)
