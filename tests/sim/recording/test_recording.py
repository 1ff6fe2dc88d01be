"""Rerun recordings: written through the TrialObserver hooks, read back from real .rrd files.

Unit tests feed the recorder synthetic trial data (robots moving along straight lines) and
read the file back with ``rerun.chunk.RrdReader``; every finished file must pass
``rerun rrd verify``. End-to-end tests record real trials (see the bottom of the file).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pytest
from rerun.chunk import RrdReader

from epso.errors import InputError
from epso.scenario import Box, Circle, load_scenario, scenario_from_dict
from sim.recording import (
    APPLICATION_ID,
    PARTIAL_SUFFIX,
    TrialRecorder,
    record_plan,
    trial_recording_id,
)
from sim.trial.observer import TrialObserver

RERUN = Path(sys.executable).with_name("rerun")
METRICS = ("speed", "tracking_error", "clearance", "wheel_speed_left", "wheel_speed_right")
DT = 0.002


# --------------------------------------------------------------------------- reading files


def verify(path: Path) -> subprocess.CompletedProcess:
    """``rerun rrd verify PATH`` (the CLI check users run)."""
    return subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=60)


def chunks(path: Path) -> dict[str, list]:
    """Every chunk of the file's recording store, by entity path."""
    out: dict[str, list] = {}
    for chunk in RrdReader(path).store().stream():
        out.setdefault(chunk.entity_path, []).append(chunk)
    return out


def _values(array: pa.Array) -> np.ndarray:
    """Flatten a (list of) (fixed-size list of) numbers column to a numpy array."""
    while pa.types.is_list(array.type) or pa.types.is_fixed_size_list(array.type):
        array = array.flatten()
    return np.asarray(array.to_numpy(zero_copy_only=False))


def column(path: Path, entity: str, component: str, width: int = 1, *, static: bool | None = None):
    """(index steps, values (n, width)) of ``component`` on ``entity``, sorted by step.

    For static chunks the step array is empty."""
    steps, values = [], []
    for chunk in chunks(path).get(entity, []):
        if static is not None and chunk.is_static != static:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        values.append(_values(batch.column(component)).reshape(-1, width))
        if "step" in batch.schema.names:
            steps.append(np.asarray(batch.column("step").to_numpy()))
    if not values:
        return np.empty(0, dtype=int), np.empty((0, width))
    vals = np.concatenate(values)
    if steps:
        st = np.concatenate(steps)
        order = np.argsort(st, kind="stable")
        return st[order], vals[order] if len(vals) == len(st) else vals
    return np.empty(0, dtype=int), vals


def rows_per_step(path: Path, entity: str, component: str) -> np.ndarray:
    """Number of instances of ``component`` in each row (e.g. arrows per control tick)."""
    counts = []
    for chunk in chunks(path).get(entity, []):
        batch = chunk.to_record_batch()
        if chunk.is_static or component not in batch.schema.names:
            continue
        counts.append(np.asarray(batch.column(component).value_lengths().to_numpy()))
    return np.concatenate(counts) if counts else np.empty(0, dtype=int)


def texts(path: Path) -> list[str]:
    """The /events TextLog texts in step order."""
    _, vals = column(path, "/events", "TextLog:text")
    return [str(v) for v in vals.ravel()]


def properties(path: Path, name: str) -> dict:
    """The current value of each field of recording property ``name``: static data is
    last-write-wins by row id (chunk order in the file is not write order)."""
    latest: dict = {}
    for chunk in chunks(path).get(f"/__properties/{name}", []):
        batch = chunk.to_record_batch()
        row_ids = batch.column("rerun.controls.RowId").to_pylist()
        for field in batch.schema.names:
            if field.startswith("rerun."):
                continue
            for row_id, value in zip(row_ids, batch.column(field).to_pylist(), strict=True):
                if value is None or (isinstance(value, list) and not value):
                    continue
                value = value[-1] if isinstance(value, list) else value
                if field not in latest or row_id > latest[field][0]:
                    latest[field] = (row_id, value)
    return {field: value for field, (_, value) in latest.items()}


# --------------------------------------------------------------------------- synthetic trials


def fake_plan(scenario, planner: str = "epso", seed: int = 3) -> SimpleNamespace:
    """A plan-shaped value: straight waypoints start -> goal, a denser tracked path, convergence."""
    robots = []
    for i, r in enumerate(scenario.robots):
        mid = (np.asarray(r.start) + np.asarray(r.goal)) / 2 + [0.0, 1.0]
        robots.append(
            SimpleNamespace(
                name=r.name,
                waypoints=np.array([r.start, mid, r.goal]),
                path=np.linspace(r.start, r.goal, 25),
                convergence=[10.0 + i, 6.0 + i, 5.0 + i, 4.5 + i],
            )
        )
    return SimpleNamespace(scenario=scenario.name, planner=planner, seed=seed, robots=robots)


def yaw_quaternions(yaw: np.ndarray) -> np.ndarray:
    """MuJoCo (w, x, y, z) quaternions of rotations about z."""
    return np.column_stack([np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)])


def synthetic_step(scenario, k: int, n: int):
    """Robots at fraction k/(n-1) of the straight line start -> goal, heading along it."""
    starts = np.array([r.start for r in scenario.robots])
    goals = np.array([r.goal for r in scenario.robots])
    a = k / max(n - 1, 1)
    xy = starts + a * (goals - starts)
    pos = np.column_stack([xy, np.full(len(xy), 0.1)])
    yaw = np.arctan2(goals[:, 1] - starts[:, 1], goals[:, 0] - starts[:, 0]) + 0.001 * k
    metrics = {
        "speed": np.full(len(xy), 1.0 + 0.001 * k),
        "tracking_error": np.arange(len(xy)) * 0.01 + 0.0001 * k,
        "clearance": scenario.clearance(xy),
        "wheel_speed_left": np.full(len(xy), 9.0),
        "wheel_speed_right": np.full(len(xy), 11.0),
    }
    return pos, yaw_quaternions(yaw), metrics


def synthetic_rays(pos: np.ndarray, k: int, n_rays: int = 15):
    """Rays fanned around +x; robot i sees (k + i) % 4 hits at 2.5 m, the rest nothing."""
    r = len(pos)
    angles = np.linspace(-math.pi / 2, math.pi / 2, n_rays)
    dirs = np.broadcast_to(np.column_stack([np.cos(angles), np.sin(angles), np.zeros(n_rays)]), (r, n_rays, 3))
    origins = np.repeat(pos[:, None, :], n_rays, axis=1)
    dist = np.full((r, n_rays), -1.0)
    for i in range(r):
        dist[i, : (k + i) % 4] = 2.5
    return origins, np.ascontiguousarray(dirs), dist


def run_synthetic(
    recorder: TrialRecorder,
    scenario,
    n_steps: int,
    *,
    plan=None,
    ray_every: int = 10,
    fail_at: int | None = None,
) -> dict:
    """Drive a recorder like the trial loop does; returns a result-JSON-like dict."""
    plan = plan if plan is not None else fake_plan(scenario)
    recorder.on_start(scenario, plan, {"planner": plan.planner, "seed": plan.seed, "dynamics": "kinematic"})
    result = None
    try:
        for k in range(n_steps):
            if fail_at is not None and k == fail_at:
                raise RuntimeError(f"controller blew up at step {k}")
            pos, quat, metrics = synthetic_step(scenario, k, n_steps)
            recorder.on_step(k, k * DT, pos, quat, metrics)
            if k % ray_every == 0:
                recorder.on_rays(k, k * DT, *synthetic_rays(pos, k // ray_every))
            if k == n_steps // 2:
                recorder.on_event(k, k * DT, "robot1: avoidance on", "WARN")
        result = {
            "status": "success",
            "sim_steps": n_steps,
            "sim_time_s": (n_steps - 1) * DT,
            "robots": [
                {"name": r.name, "final_position": [float(r.goal[0]), float(r.goal[1])]} for r in scenario.robots
            ],
        }
        return result
    finally:
        recorder.on_finish(result)


@pytest.fixture(scope="module")
def env1():
    return load_scenario("thesis-env1")


@pytest.fixture(scope="module")
def recorded(env1, tmp_path_factory):
    """One synthetic 1000-step trial of thesis-env1, flushed every 128 steps."""
    path = tmp_path_factory.mktemp("rec") / "trial.rrd"
    with TrialRecorder(path, flush_every=128) as rec:
        result = run_synthetic(rec, env1, 1000)
    return path, result, rec


# --------------------------------------------------------------------------- unit tests


def test_file_is_finalised_verifies_and_has_one_recording(recorded):
    path, _, _ = recorded
    assert path.exists() and not path.with_name(path.name + PARTIAL_SUFFIX).exists()
    proc = verify(path)
    assert proc.returncode == 0, proc.stderr
    (entry,) = RrdReader(path).recordings()
    assert entry.application_id == APPLICATION_ID
    assert entry.recording_id == trial_recording_id("thesis-env1", "epso", 3) == "thesis-env1-epso-seed3"
    assert len(RrdReader(path).blueprints()) == 1


def blueprint_fields(path: Path) -> tuple[dict, dict]:
    """(views by space origin -> (entity path, class), fields by blueprint entity path)."""
    reader = RrdReader(path)
    (blueprint,) = reader.blueprints()
    assert blueprint.application_id == APPLICATION_ID
    views, fields = {}, {}
    for chunk in reader.store(store=blueprint).stream():
        batch = chunk.to_record_batch()
        names = [k for k in batch.schema.names if not k.startswith("rerun.") and k not in ("blueprint", "log_time")]
        cols = {k: batch.column(k).to_pylist()[-1] for k in names}
        fields[chunk.entity_path] = cols
        if "ViewBlueprint:class_identifier" in cols:
            views[cols["ViewBlueprint:space_origin"][0]] = (
                chunk.entity_path,
                cols["ViewBlueprint:class_identifier"][0],
            )
    return views, fields


def test_default_blueprint_top_down_world_beside_metrics_and_events(recorded):
    path, _, _ = recorded
    views, fields = blueprint_fields(path)
    world_view, kind = views["/world"]
    assert kind == "3D"
    eye = fields[f"{world_view}/EyeControls3D"]
    np.testing.assert_allclose(eye["EyeControls3D:look_target"][0], [50.0, 50.0, 0.0])
    np.testing.assert_allclose(eye["EyeControls3D:position"][0][:2], [50.0, 50.0])  # straight above the centre
    (trail,) = fields[f"{world_view}/VisibleTimeRanges"]["VisibleTimeRanges:ranges"]
    assert trail["timeline"] == "sim_time" and trail["range"]["start"] == -10_000_000_000  # last 10 s
    for metric in METRICS:
        assert views[f"/metrics/{metric}"][1] == "TimeSeries"
    assert views["/events"][1] == "TextLog"
    for robot in ("robot1", "robot2", "robot3"):
        assert views[f"/plan/{robot}"][1] == "2D"  # a line chart (issue 23 item 16; bars before)


def test_whole_map_is_in_view_for_any_panel_down_to_the_minimum_aspect(recorded):
    """What was seen 2: the camera height fits the map's width in a panel taller than wide."""
    from sim.recording.blueprint import FOV_Y_DEG, MIN_VIEW_ASPECT

    path, _, _ = recorded
    views, fields = blueprint_fields(path)
    height = fields[f"{views['/world'][0]}/EyeControls3D"]["EyeControls3D:position"][0][2]
    half_v = height * math.tan(math.radians(FOV_Y_DEG) / 2)  # half the visible floor height
    assert MIN_VIEW_ASPECT <= 0.75
    assert half_v * MIN_VIEW_ASPECT >= 50.0 and half_v >= 50.0  # both walls of the 100 m map in view
    assert half_v * MIN_VIEW_ASPECT <= 60.0  # and not lost in margin


def test_every_tab_and_container_is_named(recorded):
    """What was seen 4: no "Vertical container" tab."""
    path, _, _ = recorded
    _, fields = blueprint_fields(path)
    containers = {e: f for e, f in fields.items() if "ContainerBlueprint:container_kind" in f}
    assert len(containers) >= 4
    names = {f.get("ContainerBlueprint:display_name", [None])[0] for f in containers.values()}
    assert None not in names
    assert {"trial metrics", "planner convergence", "plots"} <= names


def test_metric_plots_span_the_trial_with_physical_y_ranges(recorded, env1):
    """What was seen 4: x over the trial's own time span, y over the metric's physical scale."""
    path, result, _ = recorded
    views, fields = blueprint_fields(path)
    end_ns = round(max(result["sim_time_s"], 1.0) * 1e9)
    for metric in METRICS:
        view = views[f"/metrics/{metric}"][0]
        (span,) = fields[f"{view}/TimeAxis"]["TimeAxis:view_range"]
        assert span == {"start": 0, "end": end_ns}, metric
        assert fields[f"{view}/TimeAxis"]["TimeAxis:link"] == [1]  # independent of the global 60 s window
        (lo, hi) = fields[f"{view}/ScalarAxis"]["ScalarAxis:range"][0]
        assert lo <= 0.0 < hi
    (lo, hi) = fields[f"{views['/metrics/speed'][0]}/ScalarAxis"]["ScalarAxis:range"][0]
    top = max(env1.robot.max_speed, 1.0 + 0.001 * 999)  # the synthetic speed ramps 1.0 -> 1.999 m/s
    assert lo == 0.0 and top < hi <= 1.1 * top


def test_metric_range_keeps_wobbles_small_and_fits_the_data():
    from sim.recording.blueprint import metric_range

    robot = load_scenario("thesis-env1").robot
    assert metric_range("speed", 0.997, 0.99734, robot) == pytest.approx((0.0, 1.05 * robot.max_speed))
    lo, hi = metric_range("clearance", 0.2, 40.0, robot)
    assert lo == 0.0 and 40.0 < hi <= 42.0
    lo, hi = metric_range("wheel_speed_left", -14.0, 15.0, robot)
    assert lo < -14.0 and hi > 15.0
    assert metric_range("energy", float("nan"), float("nan"), robot) == (0.0, 1.05)


def test_sizes_are_in_ui_points_and_trails_differ_from_paths(recorded, env1):
    """What was seen 3: robots, trails, paths and rays keep a visible size on a 100 m map;
    the trail is not the path's colour; goal labels never sit on the robot's label."""
    from sim.recording.style import robot_color

    path, _, _ = recorded
    for i, robot in enumerate(env1.robots):
        base = f"/world/{robot.name}"
        _, marker_r = column(path, f"{base}/pose/marker", "Points3D:radii", static=True)
        _, trail_r = column(path, f"{base}/trail", "Points3D:radii", static=True)
        _, path_r = column(path, f"{base}/smoothed", "LineStrips3D:radii", static=True)
        _, ray_r = column(path, f"{base}/rays", "Arrows3D:radii", static=True)
        for r in (marker_r, trail_r, path_r, ray_r):
            assert r.ravel()[0] < 0  # negative radius = UI points
        assert -marker_r.ravel()[0] >= 5 and -ray_r.ravel()[0] >= 0.8 and -trail_r.ravel()[0] > -path_r.ravel()[0]
        _, trail_c = column(path, f"{base}/trail", "Points3D:colors", static=True)
        _, path_c = column(path, f"{base}/smoothed", "LineStrips3D:colors", static=True)
        _, marker_c = column(path, f"{base}/pose/marker", "Points3D:colors", static=True)
        assert trail_c.ravel()[0] != path_c.ravel()[0]
        rgba = int(marker_c.ravel()[0])
        assert [(rgba >> 24) & 255, (rgba >> 16) & 255, (rgba >> 8) & 255] == list(robot_color(i))
        _, labels = column(path, f"{base}/pose/marker", "Points3D:labels", static=True)
        assert str(labels.ravel()[0]) == robot.name
        _, show = column(path, f"{base}/goal", "Points3D:show_labels", static=True)
        assert not bool(show.ravel()[0])


def test_only_trial_timelines_so_no_body_stands_at_the_origin(recorded):
    """What was seen 1: no planner timeline to switch to (where bodies would sit at 0, 0)."""
    path, _, _ = recorded
    timelines = set()
    for chunk_list in chunks(path).values():
        for chunk in chunk_list:
            timelines.update(chunk.timeline_names)
    assert timelines == {"step", "sim_time"}


def test_shelf_boxes_match_scenario(recorded, env1):
    path, _, _ = recorded
    _, centers = column(path, "/world/shelves", "Boxes3D:centers", 3)
    _, half = column(path, "/world/shelves", "Boxes3D:half_sizes", 3)
    boxes = [o for o in env1.obstacles if isinstance(o, Box)]
    assert len(centers) == len(boxes) == 8
    np.testing.assert_allclose(centers[:, :2] - half[:, :2], [b.min for b in boxes], atol=1e-4)
    np.testing.assert_allclose(centers[:, :2] + half[:, :2], [b.max for b in boxes], atol=1e-4)
    np.testing.assert_allclose(2 * half[:, 2], [b.height for b in boxes], atol=1e-4)
    np.testing.assert_allclose(centers[:, 2] - half[:, 2], 0.0, atol=1e-5)  # standing on the floor
    _, walls = column(path, "/world/walls", "Boxes3D:half_sizes", 3)
    assert len(walls) == 4
    _, floor = column(path, "/world/floor", "Boxes3D:half_sizes", 3)
    np.testing.assert_allclose(2 * floor[0, :2], [100.0, 100.0])


def test_round_shelves_are_cylinders(tmp_path):
    scenario = scenario_from_dict(
        {
            "name": "round-test",
            "world": {"width": 30, "height": 20},
            "obstacles": [
                {"kind": "circle", "name": "round", "center": [15, 10], "radius": 3.0, "height": 1.5},
                {"kind": "box", "name": "shelf", "min": [5, 2], "max": [7, 8]},
            ],
            "robots": [{"name": "robot1", "start": [3, 10], "goal": [27, 10]}],
        }
    )
    path = tmp_path / "round.rrd"
    with TrialRecorder(path) as rec:
        run_synthetic(rec, scenario, 50)
    (circle,) = [o for o in scenario.obstacles if isinstance(o, Circle)]
    _, centers = column(path, "/world/shelves", "Cylinders3D:centers", 3)
    _, radii = column(path, "/world/shelves", "Cylinders3D:radii")
    _, lengths = column(path, "/world/shelves", "Cylinders3D:lengths")
    np.testing.assert_allclose(centers, [[15.0, 10.0, 0.75]])
    np.testing.assert_allclose(radii.ravel(), [3.0])
    np.testing.assert_allclose(lengths.ravel(), [1.5])
    _, box_centers = column(path, "/world/shelves", "Boxes3D:centers", 3)
    np.testing.assert_allclose(box_centers, [[6.0, 5.0, 1.0]])
    assert verify(path).returncode == 0


def test_pose_rows_equal_steps_and_last_pose_is_final(recorded, env1):
    path, result, rec = recorded
    assert rec.steps_recorded == 1000
    for i, robot in enumerate(env1.robots):
        steps, xyz = column(path, f"/world/{robot.name}/pose", "Transform3D:translation", 3)
        assert len(steps) == len(xyz) == 1000
        np.testing.assert_array_equal(steps, np.arange(1000))
        np.testing.assert_allclose(xyz[-1, :2], result["robots"][i]["final_position"], atol=1e-4)
        np.testing.assert_allclose(xyz[0, :2], robot.start, atol=1e-4)
        trail_steps, trail = column(path, f"/world/{robot.name}/trail", "Points3D:positions", 3)
        np.testing.assert_array_equal(trail_steps, steps)
        np.testing.assert_allclose(trail, xyz)


def test_quaternions_are_converted_to_xyzw(recorded, env1):
    path, _, _ = recorded
    _, q = column(path, "/world/robot1/pose", "Transform3D:quaternion", 4)
    _, wxyz, _ = synthetic_step(env1, 999, 1000)
    np.testing.assert_allclose(q[-1], wxyz[0][[1, 2, 3, 0]], atol=1e-6)
    assert abs(q[-1, 3]) > 0.1 and abs(q[-1, 2]) > 0.1  # yaw only: x = y = 0, z and w non-zero
    np.testing.assert_allclose(q[:, :2], 0.0, atol=1e-7)


def test_pose_data_is_sent_every_flush_not_held_to_the_end(recorded):
    path, _, _ = recorded
    pose_chunks = [c for c in chunks(path)["/world/robot1/pose"] if not c.is_static]
    assert sum(c.num_rows for c in pose_chunks) == 1000
    assert len(pose_chunks) == math.ceil(1000 / 128)  # one send per full buffer + the rest
    assert max(c.num_rows for c in pose_chunks) <= 128


def test_metric_series_for_every_robot(recorded, env1):
    path, _, _ = recorded
    for metric in METRICS:
        for i, robot in enumerate(env1.robots):
            steps, values = column(path, f"/metrics/{metric}/{robot.name}", "Scalars:scalars")
            assert len(steps) == 1000, (metric, robot.name)
            _, _, expected = synthetic_step(env1, 999, 1000)
            assert values[-1, 0] == pytest.approx(expected[metric][i], abs=1e-9)
            _, names = column(path, f"/metrics/{metric}/{robot.name}", "SeriesLines:names", static=True)
            assert str(names.ravel()[0]) == robot.name


def test_rays_hold_only_hits_per_control_tick(recorded, env1):
    path, _, _ = recorded
    ticks = 100  # 1000 steps, rays every 10
    ray_chunks = [c for c in chunks(path)["/world/robot1/rays"] if not c.is_static]
    assert len(ray_chunks) == math.ceil(ticks / (128 // 4))  # sent every flush_every/4 ticks, not held
    for i, robot in enumerate(env1.robots):
        steps, origins = column(path, f"/world/{robot.name}/rays", "Arrows3D:origins", 3)
        counts = rows_per_step(path, f"/world/{robot.name}/rays", "Arrows3D:vectors")
        np.testing.assert_array_equal(counts, [(k + i) % 4 for k in range(ticks)])
        _, vectors = column(path, f"/world/{robot.name}/rays", "Arrows3D:vectors", 3)
        assert len(vectors) == len(origins) == counts.sum()
        np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), 2.5, atol=1e-5)


def test_events_and_final_status(recorded):
    path, _, _ = recorded
    log = texts(path)
    assert "robot1: avoidance on" in log
    assert log[-1] == "status: success"
    steps, _ = column(path, "/events", "TextLog:text")
    assert steps[-1] == 999  # the status is logged at the last recorded step


def test_properties_hold_parameters_and_final_status(recorded):
    path, _, _ = recorded
    trial = properties(path, "trial")
    assert trial["scenario"] == "thesis-env1" and trial["planner"] == "epso" and trial["seed"] == 3
    assert json.loads(trial["parameters"])["dynamics"] == "kinematic"
    result = properties(path, "result")
    assert result["status"] == "success"
    assert result["steps_recorded"] == 1000
    assert json.loads(result["robots"])[0]["final_position"] == [10.0, 10.0]


def test_plan_paths_goals_and_convergence(recorded, env1):
    path, _, _ = recorded
    plan = fake_plan(env1)
    for i, robot in enumerate(env1.robots):
        _, planned = column(path, f"/world/{robot.name}/planned", "LineStrips3D:strips", 3)
        np.testing.assert_allclose(planned[:, :2], plan.robots[i].waypoints, atol=1e-4)
        _, smoothed = column(path, f"/world/{robot.name}/smoothed", "LineStrips3D:strips", 3)
        np.testing.assert_allclose(smoothed[:, :2], plan.robots[i].path, atol=1e-4)
        _, goal = column(path, f"/world/{robot.name}/goal", "Points3D:positions", 3)
        np.testing.assert_allclose(goal[0, :2], robot.goal)
        (chunk,) = chunks(path)[f"/plan/{robot.name}/convergence"]
        assert chunk.is_static  # shows on any timeline
        _, line = column(path, f"/plan/{robot.name}/convergence", "LineStrips2D:strips", 2)
        assert len(line) == len(plan.robots[i].convergence)  # one point per waypoint step
        _, labels = column(path, f"/plan/{robot.name}/convergence/ends", "Points2D:labels")
        assert [str(v) for v in labels.ravel()] == [f"step 0: {plan.robots[i].convergence[0]:.3f}",
                                                    f"step 3: {plan.robots[i].convergence[-1]:.3f}"]  # fmt: skip


def test_keep_every_decimates_but_keeps_the_last_step(env1, tmp_path):
    path = tmp_path / "dec.rrd"
    with TrialRecorder(path, keep_every=7, flush_every=16) as rec:
        result = run_synthetic(rec, env1, 100)
    steps, xyz = column(path, "/world/robot2/pose", "Transform3D:translation", 3)
    np.testing.assert_array_equal(steps, [*range(0, 100, 7), 99])
    np.testing.assert_allclose(xyz[-1, :2], result["robots"][1]["final_position"], atol=1e-4)
    assert rec.steps_recorded == len(steps) == 16
    assert verify(path).returncode == 0


def test_exception_mid_trial_leaves_a_verifying_file_with_steps_so_far(env1, tmp_path):
    path = tmp_path / "crash" / "trial.rrd"
    with pytest.raises(RuntimeError, match="blew up at step 300"):
        with TrialRecorder(path, flush_every=64) as rec:
            run_synthetic(rec, env1, 1000, fail_at=300)
    assert path.exists() and not path.with_name(path.name + PARTIAL_SUFFIX).exists()
    assert verify(path).returncode == 0
    steps, _ = column(path, "/world/robot3/pose", "Transform3D:translation", 3)
    np.testing.assert_array_equal(steps, np.arange(300))
    result = properties(path, "result")
    assert result["status"] == "error" and result["message"] == "RuntimeError: controller blew up at step 300"
    assert texts(path)[-1].startswith("status: error")


def test_context_manager_alone_records_the_exception_message(env1, tmp_path):
    """Without on_finish (a caller that forgot it), leaving the block still finalises."""
    path = tmp_path / "ctx.rrd"
    with pytest.raises(ValueError):
        with TrialRecorder(path) as rec:
            rec.on_start(env1, None, {"planner": "mpso", "seed": 1})
            pos, quat, metrics = synthetic_step(env1, 0, 10)
            rec.on_step(0, 0.0, pos, quat, metrics)
            raise ValueError("bad value 7")
    assert verify(path).returncode == 0
    result = properties(path, "result")
    assert result["status"] == "error" and "bad value 7" in result["message"]
    assert RrdReader(path).recordings()[0].recording_id == "thesis-env1-mpso-seed1"


def test_killed_process_leaves_only_a_partial_file_that_fails_verify(tmp_path):
    path = tmp_path / "killed.rrd"
    script = textwrap.dedent(
        f"""
        import os, signal, sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from test_recording import run_synthetic, synthetic_step, fake_plan
        from epso.scenario import load_scenario
        from sim.recording import TrialRecorder
        s = load_scenario("thesis-env1")
        rec = TrialRecorder({str(path)!r}, flush_every=50)
        rec.on_start(s, fake_plan(s), {{"planner": "epso", "seed": 3}})
        for k in range(120):
            rec.on_step(k, k * 0.002, *synthetic_step(s, k, 120))
        rec.stream.flush()
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    partial = path.with_name(path.name + PARTIAL_SUFFIX)
    assert not path.exists()
    assert partial.exists() and partial.stat().st_size > 0
    bad = verify(partial)
    assert bad.returncode != 0 and "footer" in (bad.stdout + bad.stderr).lower()


def test_rerecording_replaces_the_old_file(env1, tmp_path):
    path = tmp_path / "again.rrd"
    for n in (30, 20):
        with TrialRecorder(path) as rec:
            run_synthetic(rec, env1, n)
    steps, _ = column(path, "/world/robot1/pose", "Transform3D:translation", 3)
    assert len(steps) == 20


def test_record_plan_writes_only_the_plan(env1, tmp_path):
    plan = fake_plan(env1, planner="mpso", seed=5)
    path = record_plan(plan, "thesis-env1", tmp_path / "plans" / "plan.rrd")
    assert path == tmp_path / "plans" / "plan.rrd"
    assert verify(path).returncode == 0
    entities = chunks(path)
    assert RrdReader(path).recordings()[0].recording_id == "thesis-env1-mpso-seed5-plan"
    assert not any(e.endswith("/pose") or e.startswith("/metrics") for e in entities)
    for robot in env1.robots:
        assert {f"/world/{robot.name}/planned", f"/world/{robot.name}/smoothed", f"/world/{robot.name}/goal"} <= set(
            entities
        )
        assert f"/plan/{robot.name}/convergence" in entities
    assert properties(path, "plan")["planner"] == "mpso"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"path": "trial.txt"}, "must end in .rrd"),
        ({"keep_every": 0}, "keep_every"),
        ({"flush_every": 0}, "flush_every"),
        ({"flush_every": 10**9}, "flush_every"),
    ],
)
def test_bad_settings_are_input_errors(tmp_path, kwargs, message):
    kwargs = {"path": tmp_path / "x.rrd", **kwargs}
    with pytest.raises(InputError, match=message):
        TrialRecorder(kwargs.pop("path"), **kwargs)


def test_unknown_metric_names_are_recorded_too(env1, tmp_path):
    path = tmp_path / "extra.rrd"
    with TrialRecorder(path) as rec:
        rec.on_start(env1, None, {"planner": "epso", "seed": 0})
        for k in range(5):
            pos, quat, metrics = synthetic_step(env1, k, 5)
            rec.on_step(k, k * DT, pos, quat, {**metrics, "energy": np.full(3, float(k))})
        rec.on_finish({"status": "timeout"})
    steps, values = column(path, "/metrics/energy/robot3", "Scalars:scalars")
    np.testing.assert_array_equal(steps, np.arange(5))
    np.testing.assert_allclose(values.ravel(), np.arange(5.0))
    assert properties(path, "result")["status"] == "timeout"
    assert texts(path)[-1] == "status: timeout"
    assert os.path.getsize(path) > 0


# --------------------------------------------------------------------------- real trials


class CountingObserver(TrialObserver):
    """Forwards every hook to a recorder and counts the steps and ray ticks the trial logged."""

    def __init__(self, inner: TrialRecorder) -> None:
        self.inner = inner
        self.steps: list[int] = []
        self.last_positions: np.ndarray | None = None
        self.ray_ticks = 0

    def on_start(self, scenario, plans, parameters) -> None:  # noqa: ANN001
        self.inner.on_start(scenario, plans, parameters)

    def on_step(self, step, sim_time, positions, quaternions, metrics) -> None:  # noqa: ANN001
        self.steps.append(step)
        self.last_positions = np.array(positions)
        self.inner.on_step(step, sim_time, positions, quaternions, metrics)

    def on_rays(self, step, sim_time, origins, directions, distances) -> None:  # noqa: ANN001
        self.ray_ticks += 1
        self.inner.on_rays(step, sim_time, origins, directions, distances)

    def on_event(self, step, sim_time, text, level="INFO") -> None:  # noqa: ANN001
        self.inner.on_event(step, sim_time, text, level)

    def on_finish(self, result) -> None:  # noqa: ANN001
        self.inner.on_finish(result)


@pytest.fixture(scope="module")
def real_trial(env1, tmp_path_factory):
    """A MuJoCo trial of thesis-env1 (epso, seed 1) recorded, with result.json beside it."""
    from sim.trial import run_settings, run_trial, write_result

    out = tmp_path_factory.mktemp("trial")
    with TrialRecorder(out / "trial.rrd") as recorder:
        counter = CountingObserver(recorder)
        result = run_trial(env1, "epso", 1, settings=run_settings(time_limit_s=40.0), observer=counter)
    write_result(result, out / "result.json")
    return out / "trial.rrd", json.loads((out / "result.json").read_text()), result, counter


def test_real_trial_file_verifies_and_is_named_after_the_trial(real_trial):
    path, result_json, _, _ = real_trial
    assert verify(path).returncode == 0
    assert RrdReader(path).recordings()[0].recording_id == "thesis-env1-epso-seed1"
    result = properties(path, "result")
    assert result["status"] == result_json["status"]
    assert result["sim_steps"] == result_json["sim_steps"]
    trial = properties(path, "trial")
    assert trial["dynamics"] == "mujoco"
    assert json.loads(trial["parameters"])["trial"]["time_limit_s"] == 40.0


def test_real_trial_shelves_match_scenario(real_trial, env1):
    path, _, _, _ = real_trial
    _, centers = column(path, "/world/shelves", "Boxes3D:centers", 3)
    _, half = column(path, "/world/shelves", "Boxes3D:half_sizes", 3)
    expected = np.array([(*b.min, *b.max) for b in env1.obstacles if isinstance(b, Box)])
    got = np.column_stack([centers[:, :2] - half[:, :2], centers[:, :2] + half[:, :2]])
    np.testing.assert_allclose(got, expected, atol=1e-4)


def test_real_trial_poses_count_and_final_position(real_trial, env1):
    path, result_json, result, counter = real_trial
    assert len(counter.steps) > 100
    for i, robot in enumerate(env1.robots):
        steps, xyz = column(path, f"/world/{robot.name}/pose", "Transform3D:translation", 3)
        assert len(steps) == len(counter.steps), robot.name
        np.testing.assert_array_equal(steps, counter.steps)
        final = result_json["robots"][i]["final_position"]
        np.testing.assert_allclose(xyz[-1, :2], final, atol=1e-4)
        # the whole recorded track is the trial's own trajectory (one row per control tick)
        np.testing.assert_allclose(xyz[:, :2], result.trajectory[: len(steps), i], atol=1e-4)
        _, q = column(path, f"/world/{robot.name}/pose", "Transform3D:quaternion", 4)
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-5)


def test_real_trial_metric_series_for_every_robot(real_trial, env1):
    path, _, _, counter = real_trial
    for metric in METRICS:
        for robot in env1.robots:
            steps, values = column(path, f"/metrics/{metric}/{robot.name}", "Scalars:scalars")
            assert len(steps) == len(counter.steps), (metric, robot.name)
            assert np.isfinite(values).all(), (metric, robot.name)
    _, speed = column(path, "/metrics/speed/robot1", "Scalars:scalars")
    assert 0.5 < np.median(speed) < 1.6  # cruising near 1 m/s


def test_real_trial_rays_events_and_single_status(real_trial, env1):
    path, result_json, _, counter = real_trial
    for robot in env1.robots:
        steps, _ = column(path, f"/world/{robot.name}/rays", "Arrows3D:origins", 3)
        counts = rows_per_step(path, f"/world/{robot.name}/rays", "Arrows3D:vectors")
        assert len(counts) == counter.ray_ticks
        _, vectors = column(path, f"/world/{robot.name}/rays", "Arrows3D:vectors", 3)
        length = np.linalg.norm(vectors, axis=1)
        assert (length > 0).all() and (length <= env1.robot.ray_range + 1e-4).all()
    log = texts(path)
    status_lines = [t for t in log if t.startswith("status:")]
    assert len(status_lines) == 1 and status_lines[0].startswith(f"status: {result_json['status']}")


def test_trial_interrupted_by_an_exception_keeps_the_steps_so_far(env1, tmp_path):
    from sim.trial import run_trial

    def explode(sim_time: float, wheels: np.ndarray) -> None:
        if sim_time >= 3.0:
            raise RuntimeError("motor driver fault")

    path = tmp_path / "crashed" / "trial.rrd"
    recorder = TrialRecorder(path, flush_every=16)
    counter = CountingObserver(recorder)
    with pytest.raises(RuntimeError, match="motor driver fault"):
        run_trial(env1, "epso", 1, observer=counter, control_hook=explode)
    assert path.exists() and not path.with_name(path.name + PARTIAL_SUFFIX).exists()
    proc = verify(path)
    assert proc.returncode == 0, proc.stderr
    assert len(counter.steps) > 3 * 16  # 3 s of control ticks: several flushes before the fault
    for robot in env1.robots:
        steps, xyz = column(path, f"/world/{robot.name}/pose", "Transform3D:translation", 3)
        np.testing.assert_array_equal(steps, counter.steps)
    np.testing.assert_allclose(xyz[-1], counter.last_positions[-1], atol=1e-4)
    result = properties(path, "result")
    assert result["status"] == "error" and result["message"] == "RuntimeError: motor driver fault"
    assert texts(path)[-1] == "status: error (RuntimeError: motor driver fault)"


def test_plan_cli_record(tmp_path):
    from sim.cli import main

    path = tmp_path / "plan.rrd"
    assert main(["plan", "thesis-env1", "--planner", "mpso", "--seed", "2", "--record", str(path)]) == 0
    assert verify(path).returncode == 0
    entities = chunks(path)
    for name in ("robot1", "robot2", "robot3"):
        _, strip = column(path, f"/world/{name}/planned", "LineStrips3D:strips", 3)
        assert len(strip) >= 2
        assert f"/plan/{name}/convergence" in entities
    assert main(["plan", "thesis-env1", "--planner", "mpso", "--record", str(tmp_path / "plan.txt")]) == 2


def test_trial_cli_record_matches_result_json(tmp_path):
    """epso-sim trial --out DIR --record DIR/trial.rrd: the file agrees with DIR/result.json."""
    from sim.cli import main

    out = tmp_path / "run"
    code = main(
        ["trial", "thesis-env1", "--planner", "epso", "--seed", "1", "--time-limit", "20",
         "--out", str(out), "--record", str(out / "trial.rrd")]
    )  # fmt: skip
    assert code in (0, 1)  # 1: the trial did not succeed (a 20 s limit ends it early), still recorded
    path = out / "trial.rrd"
    assert verify(path).returncode == 0
    result = json.loads((out / "result.json").read_text())
    trial = result["parameters"]["trial"]
    substeps = round(1.0 / (trial["control_rate_hz"] * trial["timestep_s"]))
    scenario = load_scenario("thesis-env1")
    _, centers = column(path, "/world/shelves", "Boxes3D:centers", 3)
    assert len(centers) == sum(isinstance(o, Box) for o in scenario.obstacles)
    for robot in result["robots"]:
        steps, xyz = column(path, f"/world/{robot['name']}/pose", "Transform3D:translation", 3)
        # one pose per control tick, from step 0 to the last physics step
        np.testing.assert_array_equal(steps, np.arange(0, result["sim_steps"] + 1, substeps))
        np.testing.assert_allclose(xyz[-1, :2], robot["final_position"], atol=1e-4)
        for metric in METRICS:
            m_steps, _ = column(path, f"/metrics/{metric}/{robot['name']}", "Scalars:scalars")
            assert len(m_steps) == len(steps)
    assert properties(path, "result")["status"] == result["status"]
    assert RrdReader(path).recordings()[0].recording_id == "thesis-env1-epso-seed1"
