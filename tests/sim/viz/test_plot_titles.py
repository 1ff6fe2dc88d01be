"""``trial --plot`` titles at 8 and 16 robots (issue 23 item 17): every robot's status is in the
figure. Clipped text shows as dark title pixels on the image's left and right edges; the wrapped
title keeps its ink clear of both edges (the figure read back as pixels)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cliutil import cli
from PIL import Image


@pytest.mark.parametrize("scenario", ["circle-8", "crossing-16"])
def test_trial_plot_title_is_not_clipped(tmp_path: Path, scenario: str) -> None:
    png = tmp_path / "p.png"
    proc = cli("trial", scenario, "--planner", "mpso", "--dynamics", "kinematic", "--time-limit", "2",
               "--param", "swarm_size=10", "--param", "max_waypoints=4", "--plot", png, timeout=300)
    assert proc.returncode in (0, 1) and png.exists(), proc.stderr
    with Image.open(png) as im:
        img = np.asarray(im.convert("L")).astype(int)
    band = img[: int(0.12 * img.shape[0])]  # the title rows
    ink = band < 128
    assert ink.any(), "no title drawn"
    cols = np.flatnonzero(ink.any(axis=0))
    assert cols.min() > 20 and cols.max() < img.shape[1] - 20, (cols.min(), cols.max(), img.shape)  # was 5..898 of 902
