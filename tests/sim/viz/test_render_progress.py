"""Long renders say how far they are off a TTY (issue 23 item 18): ``render --video`` with stderr
piped prints a progress line every tenth of the simulated time, then the usual summary."""

from __future__ import annotations

import re
from pathlib import Path

from cliutil import cli


def test_render_video_prints_progress_lines_off_a_tty(tmp_path: Path) -> None:
    out = tmp_path / "v.mp4"
    proc = cli("render", "corridor-bay", "--planner", "epso-safe", "--video", out, "--width", "320",
               "--time-limit", "10", timeout=600)
    assert proc.returncode == 0 and out.stat().st_size > 0, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if "(video): " in ln]
    percents = [int(m.group(1)) for ln in lines if (m := re.search(r"\((\d+) %\)", ln))]
    assert percents and percents == sorted(percents) and percents[-1] == 100, proc.stderr
    assert len(percents) >= 5 and all(re.search(r"\d+/10 sim-s", ln) for ln in lines), lines
