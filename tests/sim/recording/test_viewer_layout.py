"""What a user sees in the viewer (issue 23 item 16), asserted on what the .rrd file holds.

A 16-robot recording (crossing-16, a real epso plan, synthetic steps) is read back with
``rerun.chunk.RrdReader``: each tracked path is one continuous line strip drawn above every
planned polyline (at one height the dark waypoint line painted over it in pieces); the plots
hide their legends (they covered the last ~10 % of each metric and listed 3 of 16 robots) and
a key lists every robot; event rows fit a row of the full-width log; labels read on the floor;
every robot has a pose before its marker reaches the viewer; convergence is a line.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from rerun.chunk import RrdReader
from test_recording import blueprint_fields, chunks, column, run_synthetic, texts

from epso.palette import FLOOR_RGB
from epso.planners import plan as make_plan
from epso.scenario import load_scenario, scenario_from_dict
from sim.recording import TrialRecorder, record_plan
from sim.recording.recorder import EVENT_WIDTH
from sim.recording.style import contrast_ratio, label_color, robot_color

STATUS_16 = (
    "status: collision (epso ended collision: 0 shelf/wall and 4 robot contact event(s) (counted per robot); "
    "robot1 collision: 0 shelf/wall and 1 robot contact event(s), the first at 33.92 s at (32.03, 33.06); "
    "robot2 stuck: made no progress for 20 s, given up at 56.7 s at (31.84, 31.48): deadlocked with robot6, "
    "robot9 (its safety stop holds it; they yield to it); robot4 timeout: still driving at the time limit "
    "(60 s), 9.49 m from its goal; robot16 timeout: still driving at the time limit (60 s), 31.08 m from its goal)"
)
"""The shape of the status line of a real 16-robot trial (crossing-16, epso, kinematic, 60 s)."""


@pytest.fixture(scope="module")
def crossing():
    scenario = load_scenario("crossing-16")
    return scenario, make_plan(scenario, "epso", 0)


@pytest.fixture(scope="module")
def recorded16(crossing, tmp_path_factory):
    """A 16-robot recording: the real plan, 300 synthetic steps, the 16-robot status event."""
    scenario, plan = crossing
    path = tmp_path_factory.mktemp("rec16") / "trial.rrd"

    class WithStatus(TrialRecorder):
        def on_finish(self, result):  # noqa: ANN001
            if result is not None:
                self.on_event(299, 299 * 0.002, STATUS_16, "WARN")
            super().on_finish(result)

    with WithStatus(path, flush_every=64) as rec:
        run_synthetic(rec, scenario, 300, plan=plan)
    return path


def _strips(path, entity: str) -> list[np.ndarray]:
    """The line strips (each (n, 3)) of a static LineStrips3D entity."""
    (chunk,) = chunks(path)[entity]
    (row,) = chunk.to_record_batch().column("LineStrips3D:strips").to_pylist()
    return [np.asarray(strip, dtype=float) for strip in row]


def test_each_tracked_path_is_one_continuous_strip_above_every_planned_line(crossing, recorded16):
    """Before: planned and tracked lines both at z = 0.05, so the dark waypoint polyline
    painted over the tracked path wherever the two coincided (the path drew in fragments)."""
    scenario, plan = crossing
    tracked_z, planned_z = [], []
    for robot in plan.robots:
        (path,) = _strips(recorded16, f"/world/{robot.name}/smoothed")  # one strip, not pieces
        assert np.isfinite(path).all()
        np.testing.assert_allclose(path[:, :2], robot.path, atol=1e-4)  # every point, in order
        steps = np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1)
        assert steps.max() <= np.linalg.norm(np.diff(robot.path, axis=0), axis=1).max() + 1e-4  # no jump (float32)
        (planned,) = _strips(recorded16, f"/world/{robot.name}/planned")
        tracked_z.extend(path[:, 2])
        planned_z.extend(planned[:, 2])
    assert min(tracked_z) - max(planned_z) >= 0.05  # every tracked path above every planned line
    assert min(planned_z) > 0.0  # and the planned lines above the floor's top


def test_metric_plots_hide_their_legends_and_a_key_lists_all_sixteen_robots(crossing, recorded16):
    """Before: a legend in each plot's top-right corner covered its last ~10 % (where robots
    arrive) and, 16 robots tall, showed robot1-3 only."""
    scenario, _ = crossing
    views, fields = blueprint_fields(recorded16)
    for metric in ("speed", "tracking_error", "clearance", "wheel_speed_left", "wheel_speed_right"):
        assert fields[f"{views[f'/metrics/{metric}'][0]}/PlotLegend"]["PlotLegend:visible"] == [False]
    assert views["/legend"][1] == "2D"
    _, names = column(recorded16, "/legend/names", "Points2D:labels")
    assert [str(n) for n in names.ravel()] == [r.name for r in scenario.robots]
    _, colours = column(recorded16, "/legend", "Points2D:colors")
    rgb = [[(int(c) >> 24) & 255, (int(c) >> 16) & 255, (int(c) >> 8) & 255] for c in colours.ravel()]
    assert rgb == [list(robot_color(i)) for i in range(16)]
    _, places = column(recorded16, "/legend", "Points2D:positions", 2)
    assert len({tuple(p) for p in places}) == 16  # a place each


def test_event_rows_fit_and_the_log_spans_the_window(recorded16):
    """Before: the 16-robot status was one ~2,000-character row in a log 2/5 of the window wide
    beside an entity-path column that always said /events: the row was cut."""
    rows = texts(recorded16)
    assert max(len(r) for r in rows) <= EVENT_WIDTH
    for robot in ("robot1", "robot2", "robot4", "robot16"):  # each robot's clause starts a row
        assert any(r.startswith(f"{robot} ") for r in rows), robot
    joined = " ".join(r.strip() for r in rows)
    for clause in ("deadlocked with robot6, robot9 (its safety stop holds it; they yield to it)",
                   "31.08 m from its goal"):  # fmt: skip
        assert clause in joined  # nothing lost in the wrapping
    views, fields = blueprint_fields(recorded16)
    events = views["/events"][0]
    root = [f for f in fields.values() if f.get("ContainerBlueprint:display_name") == ["trial"]][0]
    assert events.lstrip("/") in root["ContainerBlueprint:contents"]  # a row of the whole window, under map and plots
    columns = fields[f"{events}/TextLogColumns"]["TextLogColumns:text_log_columns"]
    assert {"kind": 1, "visible": False} in columns  # no entity-path column


def test_robot_labels_read_on_the_floor(crossing, recorded16):
    """Before: a label is written in its point's colour, so robot7's yellow label had contrast
    1.04 on the floor (robot9's lime 1.08, robot5's cyan 1.43)."""
    scenario, _ = crossing
    white = np.array([255, 255, 255])
    before = [contrast_ratio(robot_color(i), np.array(FLOOR_RGB[0])) for i in range(16)]
    assert min(before) < 1.5  # the robot colours themselves cannot carry text
    for i, robot in enumerate(scenario.robots):
        base = f"/world/{robot.name}/pose"
        _, show = column(recorded16, f"{base}/marker", "Points3D:show_labels", static=True)
        assert not bool(show.ravel()[0])  # the coloured marker shows no label
        _, labels = column(recorded16, f"{base}/label", "Points3D:labels", static=True)
        _, colours = column(recorded16, f"{base}/label", "Points3D:colors", static=True)
        rgba = int(colours.ravel()[0])
        rgb = np.array([(rgba >> 24) & 255, (rgba >> 16) & 255, (rgba >> 8) & 255])
        assert str(labels.ravel()[0]) == robot.name
        np.testing.assert_array_equal(rgb, label_color(i))
        assert contrast_ratio(rgb, white) >= 4.5 and contrast_ratio(rgb, np.array(FLOOR_RGB[0])) >= 2.8
        hue = lambda c: np.arctan2(*(np.asarray(c, float) - np.mean(c))[[1, 0]])  # noqa: E731
        if np.ptp(robot_color(i)) > 40:  # a shade of the robot's own colour, not black
            assert abs(np.angle(np.exp(1j * (hue(rgb) - hue(robot_color(i)))))) < 0.2


def test_every_robot_has_a_pose_before_its_marker_in_the_file(crossing, recorded16):
    """Before: the markers (static) came in the file's first chunks and a robot's pose only with
    its first block, so while the viewer loaded, a label (robot16's) stood at the world origin.
    Now the bodies and markers follow the first block of poses."""
    scenario, _ = crossing
    order = [(c.entity_path, c.is_static) for c in RrdReader(recorded16).stream()]
    for robot in scenario.robots:
        first_pose = order.index((f"/world/{robot.name}/pose", False))
        assert first_pose < order.index((f"/world/{robot.name}/pose/marker", True)), robot.name
        assert first_pose < order.index((f"/world/{robot.name}/pose/label", True)), robot.name
        steps, xyz = column(recorded16, f"/world/{robot.name}/pose", "Transform3D:translation", 3, static=False)
        assert steps[0] == 0
        np.testing.assert_allclose(xyz[0, :2], robot.start, atol=1e-9)


def test_convergence_is_a_line_spanning_its_chart(tmp_path):
    """Before: bars from 0 of a fitness that moved 2 % (50 -> 49) were a row of flat bars."""
    from types import SimpleNamespace

    from sim.recording.style import CHART_H, chart_width

    fitness = [50.0, 49.6, 49.3, 49.1, 49.0]
    robot = SimpleNamespace(name="robot1", waypoints=np.array([[2.0, 2.0], [8.0, 8.0]]),
                            path=np.linspace([2.0, 2.0], [8.0, 8.0], 10), convergence=fitness)  # fmt: skip
    plan = SimpleNamespace(planner="epso", seed=0, robots=[robot])
    scenario = {"name": "one", "world": {"width": 10, "height": 10},
                "robots": [{"name": "robot1", "start": [2, 2], "goal": [8, 8]}]}  # fmt: skip
    path = record_plan(plan, scenario_from_dict(scenario), tmp_path / "plan.rrd")
    (chunk,) = chunks(path)["/plan/robot1/convergence"]
    (row,) = chunk.to_record_batch().column("LineStrips2D:strips").to_pylist()
    (line,) = [np.asarray(s, dtype=float) for s in row]
    assert len(line) == len(fitness)
    np.testing.assert_allclose(line[:, 0], np.linspace(0.0, chart_width(1), len(fitness)))  # steps across
    np.testing.assert_allclose(line[[0, -1], 1], [-CHART_H, 0.0])  # best fitness fills the height
    assert all(b > a for a, b in itertools.pairwise(line[:, 1]))  # falling fitness: the line goes down
    views, fields = blueprint_fields(path)
    assert views["/plan/robot1"][1] == "2D"
    bounds = fields[f"{views['/plan/robot1'][0]}/VisualBounds2D"]
    (rng,) = bounds["VisualBounds2D:range"]
    assert rng["x_range"][0] < 0.0 < chart_width(1) < rng["x_range"][1]  # the view shows the box whole
    assert rng["y_range"][0] < -CHART_H and rng["y_range"][1] > 0.0


def test_cli_trial_recording_of_sixteen_robots(tmp_path):
    """The same through the CLI on a real 16-robot trial (3 s, kinematic: every robot times out,
    so the status names all 16): a key of 16, no plot legend, every event row whole, paths
    above planned lines, each robot's first pose ahead of its marker, readable labels."""
    import subprocess
    import sys

    rrd = tmp_path / "t.rrd"
    r = subprocess.run([sys.executable, "-m", "sim.cli", "trial", "crossing-16", "--planner", "epso",
                        "--dynamics", "kinematic", "--time-limit", "3", "--exit-zero", "--out", str(tmp_path / "o"),
                        "--record", str(rrd)], capture_output=True, text=True, timeout=600)  # fmt: skip
    assert r.returncode == 0, r.stdout[-600:] + r.stderr[-600:]
    names = [f"robot{i}" for i in range(1, 17)]
    _, key = column(rrd, "/legend/names", "Points2D:labels")
    assert [str(n) for n in key.ravel()] == names
    views, fields = blueprint_fields(rrd)
    assert fields[f"{views['/metrics/speed'][0]}/PlotLegend"]["PlotLegend:visible"] == [False]
    rows = texts(rrd)
    assert max(len(row) for row in rows) <= EVENT_WIDTH
    status = rows[[k for k, row in enumerate(rows) if row.startswith("status: ")][-1]:]
    assert len(status) >= 16  # a row per robot clause (robot1's follows "epso ended timeout:")
    for name in names:  # every robot's clause is there whole
        assert any(f"{name} timeout: still driving at the time limit (3 s)" in row for row in status), name
    order = [(c.entity_path, c.is_static) for c in RrdReader(rrd).stream()]
    for i, name in enumerate(names):
        (path,) = _strips(rrd, f"/world/{name}/smoothed")
        (planned,) = _strips(rrd, f"/world/{name}/planned")
        assert path[:, 2].min() > planned[:, 2].max()
        assert order.index((f"/world/{name}/pose", False)) < order.index((f"/world/{name}/pose/marker", True))
        assert contrast_ratio(label_color(i), np.array([255, 255, 255])) >= 4.5
