"""The trial figure (``epso-sim trial --plot``): read back as pixels, not trusted as written."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from epso.palette import robot_rgb
from epso.scenario import scenario_from_dict
from sim.viz.trial_figure import FIGURE_DPI, draw_trial, plot_trial, tracks_from_result

SCENARIO = {
    "name": "figure-test",
    "world": {"width": 30, "height": 20},
    "obstacles": [{"kind": "box", "name": "rack", "min": [12, 6], "max": [18, 14]}],
    "robots": [
        {"name": "r1", "start": [3, 10], "goal": [27, 10]},
        {"name": "r2", "start": [27, 3], "goal": [3, 17]},
    ],
}


def _result() -> dict:
    """A result-JSON dict in the contract's shape: plan path, driven trajectory, events, status."""
    planned1 = [[3, 10], [10, 4], [20, 4], [27, 10]]
    driven1 = [[3, 10], [10, 4.6], [20, 4.6], [24, 7.6]]
    planned2 = [[27, 3], [22, 17], [3, 17]]
    driven2 = [[27, 3], [22.4, 16.4], [3.2, 16.8]]
    return {
        "scenario": "figure-test", "planner": "epso", "seed": 3, "dynamics": "mujoco", "status": "collision",
        "robots": [
            {"name": "r1", "status": "collision", "reason": "touched rack", "trajectory": driven1,
             "plan": {"path": planned1, "waypoints": planned1},
             "events": [{"t": 5.0, "kind": "avoid_on", "xy": [10, 4.6]},
                        {"t": 7.0, "kind": "avoid_off", "xy": [14, 4.6]},
                        {"t": 20.0, "kind": "contact", "xy": [24, 7.6]},
                        {"t": 21.0, "kind": "stop", "xy": [24, 7.6]}]},
            {"name": "r2", "status": "success", "reason": "", "trajectory": driven2,
             "plan": {"path": planned2, "waypoints": planned2},
             "events": [{"t": 30.0, "kind": "goal", "xy": [3.2, 16.8]}]},
        ],
    }  # fmt: skip


def _near(img: np.ndarray, rgb, tol: float = 40.0) -> np.ndarray:
    return np.linalg.norm(img[..., :3].astype(float) - np.asarray(rgb, dtype=float), axis=-1) < tol


def test_png_structure_size_colours_and_markers(tmp_path):
    scenario = scenario_from_dict(SCENARIO)
    out = plot_trial(_result(), scenario, tmp_path / "fig" / "trial.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = np.asarray(Image.open(out).convert("RGB"))
    h, w = img.shape[:2]
    assert w > h > 400 and (w, h) == pytest.approx((FIGURE_DPI * (6 * 1.5 + 2.2), FIGURE_DPI * 6.8), abs=2)
    assert _near(img, (89, 89, 89), 10).mean() > 0.02  # the map's shelves and walls (grey 0.35)
    for i in range(2):
        assert _near(img, robot_rgb(i)).sum() > 800, f"robot {i} colour"
    assert _near(img, (255, 0, 255), 30).sum() > 30  # contact: magenta cross (over the stop square)
    assert _near(img, (255, 215, 0), 30).sum() > 30  # goal reached: gold star


def test_planned_is_dashed_and_driven_is_solid():
    """Sample the rendered axes along each line: the driven one is continuous, the planned one has gaps."""
    scenario = scenario_from_dict(SCENARIO)
    result = _result()
    fig = Figure(figsize=(9, 6), dpi=150)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    assert draw_trial(ax, scenario, result) == 4  # two planned paths, two trajectories
    canvas.draw()
    img = np.asarray(canvas.buffer_rgba())[..., :3]
    height = img.shape[0]

    def coverage(points, rgb) -> float:
        pts = np.asarray(points, float)
        seg = np.concatenate([np.linspace(a, b, 60, endpoint=False) for a, b in zip(pts[:-1], pts[1:], strict=True)])
        px = ax.transData.transform(seg)
        hits = [_near(img[height - 1 - round(y), round(x)], rgb, 80) for x, y in px]  # the pixel under the line
        return float(np.mean(hits))

    r2 = result["robots"][1]
    assert coverage(r2["trajectory"], robot_rgb(1)) > 0.95
    assert 0.4 < coverage(r2["plan"]["path"], robot_rgb(1)) < 0.9


def test_old_results_without_trajectories_draw_only_the_map():
    scenario = scenario_from_dict(SCENARIO)
    old = {"robots": [{"name": "r1", "reached": True}, {"name": "r2", "reached": False}]}
    tracks = tracks_from_result(old, scenario)
    assert [t.status for t in tracks] == ["reached", "not reached"]
    fig = Figure()
    assert draw_trial(fig.add_subplot(), scenario, old) == 0


def test_cli_trial_plot_writes_the_figure_and_checks_the_path_first(tmp_path, capsys):
    from sim.cli import main

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({**SCENARIO, "obstacles": [], "robots": SCENARIO["robots"][:1]}))
    out = tmp_path / "trial.png"
    code = main(["trial", str(path), "--planner", "epso-safe", "--seed", "0", "--plot", str(out),
                 "--out", str(tmp_path / "run")])  # fmt: skip
    assert code == 0
    assert f"figure (epso-safe): {out}" in capsys.readouterr().out
    img = np.asarray(Image.open(out).convert("RGB"))
    assert _near(img, robot_rgb(0)).sum() > 500
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    assert result["status"] == "success"
    (robot,) = result["robots"]
    assert len(robot["trajectory"]) >= 2 and robot["plan"]["path"]  # what the figure drew from
    assert [e["kind"] for e in robot["events"]][-1] == "goal"
    assert _near(img, (255, 215, 0), 30).sum() > 30  # its goal star
    bad = tmp_path / "never" / "trial.jpg"
    assert main(["trial", str(path), "--planner", "epso-safe", "--plot", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --plot:") and ".png" in err and "Traceback" not in err
    assert not bad.parent.exists()
