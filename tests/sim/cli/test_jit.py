"""The first-run note: the CLI says when the per-tick kernels are about to compile (sim.cli.first_run)."""

from __future__ import annotations

from sim.cli import main
from sim.cli.first_run import FIRST_RUN_NOTE, kernels_cached


def test_cache_index_beside_the_source_counts_as_compiled(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # no user-wide cache either
    assert main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"]) == 1  # a timeout, compiled
    assert kernels_cached()


def test_an_empty_numba_cache_dir_means_a_first_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not kernels_cached()
    main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"])
    assert FIRST_RUN_NOTE in capsys.readouterr().err.splitlines()
    (tmp_path / "work" / "sim" / "trial").mkdir(parents=True)
    (tmp_path / "work" / "sim" / "trial" / "monitor.bookkeep-201.py311.nbi").write_bytes(b"")
    assert kernels_cached()
    main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"])
    assert FIRST_RUN_NOTE not in capsys.readouterr().err
