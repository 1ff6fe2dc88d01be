"""Off a terminal, long commands print plain progress lines (sim.cli.progress): a trial only once it
has run LONG_TRIAL_S of wall time, so short trials' stderr is unchanged (a 500-robot MAPF trial ran
for 15 minutes without a word)."""

from __future__ import annotations

import contextlib
import io
import time

from sim.cli.progress import sim_time_bar
from sim.cli.trial import LONG_TRIAL_S


def _printed(after_s: float, pause_at: float | None = None) -> list[str]:
    """The lines a piped stderr gets from ten simulated seconds of progress calls."""
    err = io.StringIO()  # not a TTY
    with contextlib.redirect_stderr(err), sim_time_bar("epso seed 0", lines=True, after_s=after_s) as progress:
        assert progress is not None
        for k in range(1, 11):
            if pause_at is not None and k == pause_at:
                time.sleep(0.3)
            progress(float(k), 10.0)
    return err.getvalue().splitlines()


def test_a_long_run_prints_a_line_every_tenth_and_a_short_one_nothing() -> None:
    every = _printed(after_s=0.0)
    assert [ln.split(" sim-s")[0] for ln in every] == [f"epso seed 0: {k}/10" for k in range(1, 11)]
    assert all("% ), " not in ln and " s elapsed" in ln for ln in every)
    assert _printed(after_s=3600.0) == []  # a trial shorter than the quiet time prints nothing
    late = _printed(after_s=0.2, pause_at=6)  # past the quiet time from the 6th tenth on
    assert [ln.split(":")[1].split(" sim-s")[0].strip() for ln in late] == ["6/10", "7/10", "8/10", "9/10", "10/10"]
    assert 5.0 <= LONG_TRIAL_S <= 60.0


def test_no_callback_off_a_terminal_without_lines() -> None:
    with contextlib.redirect_stderr(io.StringIO()), sim_time_bar("x") as progress:
        assert progress is None
