"""The first-run note: the CLI says when the per-tick kernels are about to compile (sim.cli.first_run)."""

from __future__ import annotations

import os

from sim.cli import main
from sim.cli.first_run import FIRST_RUN_NOTE, kernels_cached
from sim.jit.cache import keyed_dir


def test_a_trial_leaves_its_kernels_in_the_keyed_cache():
    assert os.environ["NUMBA_CACHE_DIR"] == str(keyed_dir())  # sim.jit.cache set it at import
    assert main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"]) == 1  # a timeout, compiled
    assert kernels_cached()


def test_an_empty_numba_cache_dir_means_a_first_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not kernels_cached()
    main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"])
    assert FIRST_RUN_NOTE in capsys.readouterr().err.splitlines()
    trial_dir = keyed_dir() / "work" / "sim" / "trial"  # numba's layout under the keyed directory
    trial_dir.mkdir(parents=True)
    (trial_dir / "monitor.bookkeep-201.py311.nbi").write_bytes(b"")
    assert kernels_cached()
    main(["trial", "thesis-env1", "--planner", "mpso", "--time-limit", "1"])
    assert FIRST_RUN_NOTE not in capsys.readouterr().err
