"""Offscreen snapshots: golden images (RMS within a tolerance) and structure (what is where)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epso.errors import InputError
from epso.palette import rgba01, robot_rgb
from epso.scenario import load_scenario
from sim.scene import build_scene
from sim.scene.cameras import top_view_pixels
from sim.viz.renderer import load_png, render_image, render_snapshot, save_png

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "golden"
SIZE = (400, 300)
RMS_TOLERANCE = 8.0
"""Grey levels (0-255). Renders are bit-identical on one GL stack, not across stacks (edges, AA)."""


@pytest.fixture(scope="module")
def env1():
    return load_scenario("thesis-env1")


@pytest.fixture(scope="module")
def env1_paths(env1) -> dict[str, np.ndarray]:
    """Hand-made paths (not a planner's, so planner changes never move the goldens)."""
    out = {}
    for i, r in enumerate(env1.robots):
        mid = (0.5 * (r.start[0] + r.goal[0]), 50.0 + (8.0 if i % 2 else -8.0))
        t = np.linspace(0, 1, 40)[:, None]
        out[r.name] = np.vstack([(1 - t) * np.array(r.start) + t * np.array(mid),
                                 (1 - t[1:]) * np.array(mid) + t[1:] * np.array(r.goal)])
    return out


@pytest.fixture(scope="module")
def renders(env1, env1_paths) -> dict[str, np.ndarray]:
    scene = build_scene(env1, with_rays=False)
    views = {}
    for camera in ("top", "perspective"):
        views[camera] = render_image(scene, camera=camera, width=SIZE[0], height=SIZE[1])
        views[f"{camera}-paths"] = render_image(scene, camera=camera, width=SIZE[0], height=SIZE[1], paths=env1_paths)
    return views


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a.astype(float) - b.astype(float)) ** 2)))


def _shelf_coloured(img: np.ndarray) -> np.ndarray:
    """Pixels of the amber shelf colour, however lit (not robots, floor, walls or sky)."""
    r, g, b = (img[..., k].astype(float) for k in range(3))
    return (r > 150) & (r - b > 90) & (g > 0.45 * r) & (g < 0.95 * r)


def _close_to(img: np.ndarray, rgba, tol: float = 70.0) -> np.ndarray:
    target = np.array(rgba[:3]) * 255
    return np.linalg.norm(img.astype(float) - target, axis=-1) < tol


@pytest.mark.parametrize("view", ["top", "top-paths", "perspective", "perspective-paths"])
def test_snapshot_matches_its_golden(view: str, renders, update_goldens: bool) -> None:
    golden = GOLDEN_DIR / f"thesis-env1-{view}.png"
    image = renders[view]
    if update_goldens:
        save_png(image, golden)
    assert golden.is_file(), f"{golden} missing: run `python -m pytest tests/sim/viz/test_render.py --update-goldens`"
    reference = load_png(golden)
    assert reference.shape == image.shape
    rms = _rms(image, reference)
    assert rms <= RMS_TOLERANCE, f"{view}: RMS {rms:.2f} from its golden (regenerate on purpose with --update-goldens)"


@pytest.mark.parametrize("view", ["top", "top-paths", "perspective", "perspective-paths"])
def test_snapshot_is_not_blank(view: str, renders) -> None:
    img = renders[view]
    assert img.shape == (SIZE[1], SIZE[0], 3) and img.dtype == np.uint8
    assert img.std() > 20
    assert len(np.unique(img.reshape(-1, 3) // 16, axis=0)) > 20  # many colours, not a flat fill
    assert _shelf_coloured(img).mean() > 0.02


def test_top_view_puts_shelf_pixels_where_the_shelves_are(env1, renders) -> None:
    img = renders["top"]
    shelfish = _shelf_coloured(img)
    W, H = SIZE
    cols, rows = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    # invert the camera mapping: the world point under each pixel centre
    corner = top_view_pixels(env1, np.array([[0.0, 0.0], [1.0, 1.0]]), W, H)
    px_per_m = corner[1, 0] - corner[0, 0]
    world = np.column_stack([(cols.ravel() - corner[0, 0]) / px_per_m, (corner[0, 1] - rows.ravel()) / px_per_m])
    inside_world = env1.in_world(world)
    sd = env1.signed_distance(world)
    obstacle_sd = np.full(len(world), np.inf)
    from epso.scenario import box_signed_distance

    boxes = np.array([[*o.min, *o.max] for o in env1.obstacles])
    obstacle_sd = box_signed_distance(world, boxes).min(axis=1)
    deep_inside = inside_world & (obstacle_sd < -2 / px_per_m) & (sd < 0)
    wall_sd = box_signed_distance(world, np.array([[*w.min, *w.max] for w in env1.walls])).min(axis=1)
    deep_inside &= wall_sd > 0  # walls are taller than the stations they overlap: they show on top
    free = inside_world & (sd > 2 / px_per_m)
    starts = np.array([r.start for r in env1.robots])
    free &= (np.linalg.norm(world[:, None] - starts[None], axis=2) > 3.0).all(axis=1)  # robot marks
    flat = shelfish.ravel()
    assert deep_inside.sum() > 1000 and free.sum() > 50000
    assert flat[deep_inside].mean() > 0.98
    assert flat[free].mean() < 0.005


def test_top_view_pixel_mapping_matches_the_image(env1, renders) -> None:
    img = renders["top"]
    for o in env1.obstacles:
        c = np.array([[0.5 * (o.min[0] + o.max[0]), 0.5 * (o.min[1] + o.max[1])]])
        col, row = top_view_pixels(env1, c, *SIZE)[0]
        if min(o.max[0] - o.min[0], o.max[1] - o.min[1]) >= 5:
            assert _shelf_coloured(img)[int(row), int(col)], o.name


def test_overlay_draws_each_path_and_goal_in_its_robot_colour(env1, env1_paths, renders) -> None:
    img = renders["top-paths"]
    plain = renders["top"]
    for i, r in enumerate(env1.robots):
        path = env1_paths[r.name]
        probe = path[len(path) // 4]  # a quarter of the way, away from crossings
        col, row = top_view_pixels(env1, probe[None], *SIZE)[0].astype(int)
        window = img[row - 2 : row + 3, col - 2 : col + 3]
        assert _close_to(window, rgba01(robot_rgb(i))).any(), f"{r.name}: path colour missing at {probe}"
        assert not _close_to(plain[row - 2 : row + 3, col - 2 : col + 3], rgba01(robot_rgb(i))).any()
        gc, gr = top_view_pixels(env1, np.array([r.goal]), *SIZE)[0].astype(int)
        ring = img[gr - 4 : gr + 5, gc - 4 : gc + 5]
        assert _close_to(ring, rgba01(robot_rgb(i))).any(), f"{r.name}: goal marker missing"


def test_default_top_view_has_the_worlds_aspect_so_no_empty_side_margins(env1) -> None:
    from epso.scenario import scenario_from_dict

    assert render_image(env1, width=120).shape == (120, 120, 3)
    wide = scenario_from_dict({"name": "wide", "world": {"width": 40, "height": 10},
                               "robots": [{"name": "a", "start": [2, 5], "goal": [38, 5]}]})  # fmt: skip
    img = render_image(wide, width=200)
    assert img.shape == (50, 200, 3)
    corners = top_view_pixels(wide, np.array([[0.0, 0.0], [40.0, 10.0]]), 200, 50)
    assert corners[0, 0] < 3 and corners[1, 0] > 197  # the walls reach the image's sides
    assert render_image(env1, camera="perspective", width=160).shape == (120, 160, 3)


def test_top_view_has_a_scale_bar_and_robot_labels(env1) -> None:
    """Drawn over the render: a black bar with its length bottom-left, names beside the robots."""
    from sim.viz.annotate import scale_bar_length

    plain = render_image(env1, width=600, annotate=False)
    marked = render_image(env1, width=600)
    changed = np.abs(marked.astype(int) - plain.astype(int)).sum(axis=-1) > 30
    rows, cols = np.nonzero(changed)
    corner = (rows > 520) & (cols < 200)
    assert corner.sum() > 300  # the scale bar's box and bar
    px_per_m = 600 / (1.02 * 100)  # the top camera shows 102 m over 600 px
    bar_m = scale_bar_length(px_per_m, 600)
    assert bar_m == 20  # the longest round length within 1/5 of the width
    black = (marked[520:, :200] < 40).all(axis=-1)
    assert black.sum() > 2 * bar_m * px_per_m  # a bar of that length, at least 2 px thick
    for i, r in enumerate(env1.robots):
        col, row = top_view_pixels(env1, np.array([r.start]), 600, 600)[0].astype(int)
        label = marked[row - 30 : row, col : col + 80]
        assert _close_to(label, rgba01(robot_rgb(i)), 60).sum() > 20, f"{r.name}: label missing"
        assert changed[row - 30 : row, col : col + 80].sum() > 40


def test_rendering_is_deterministic_in_process(env1) -> None:
    a = render_image(env1, camera="top", width=96, height=72)
    b = render_image(env1, camera="top", width=96, height=72)
    np.testing.assert_array_equal(a, b)


def test_render_snapshot_writes_a_png_and_can_simulate_standing_still(env1, tmp_path) -> None:
    out = render_snapshot(env1, tmp_path / "snap.png", camera="perspective", width=160, height=120, time=0.5)
    img = load_png(out)
    assert img.shape == (120, 160, 3) and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"camera": "side"}, "camera"),
        ({"width": 8}, "width"),
        ({"height": 99999}, "height"),
        ({"paths": {"nobody": np.zeros((3, 2))}}, "paths"),
        ({"paths": {"robot1": np.zeros((3, 3))}}, "paths.robot1"),
        ({"time": -1.0}, "time"),
    ],
)
def test_bad_render_requests_are_input_errors(env1, kwargs: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        render_image(env1, **kwargs)


SMALL = """\
name: small
world: {width: 20, height: 20}
obstacles:
  - {kind: box, name: rack, min: [8, 5], max: [12, 15]}
robots:
  - {name: a, start: [3, 10], goal: [17, 10]}
"""


def test_cli_render_overlays_the_planners_paths(tmp_path, capsys) -> None:
    from sim.cli import main

    scenario = tmp_path / "small.yaml"
    scenario.write_text(SMALL)
    plain, planned = tmp_path / "plain.png", tmp_path / "planned.png"
    size = ["--width", "120", "--height", "120"]
    assert main(["render", str(scenario), "-o", str(plain), *size]) == 0
    assert main(["render", str(scenario), "-o", str(planned), *size, "--planner", "mpso", "--seed", "0"]) == 0
    assert "paths of mpso seed 0" in capsys.readouterr().out
    a, b = load_png(plain), load_png(planned)
    assert a.shape == b.shape == (120, 120, 3)
    blue = rgba01(robot_rgb(0))
    assert _close_to(b, blue).sum() > _close_to(a, blue).sum() + 50  # the path and goal were drawn
    assert main(["render", str(scenario), "-o", str(plain), "--seed", "1"]) == 2  # a seed needs a planner
    assert main(["render", str(scenario), "-o", str(tmp_path / "x.jpg")]) == 2
    capsys.readouterr()
    assert main(["render", str(scenario), "-o", str(plain), "--camera", "side"]) == 2
    assert capsys.readouterr().err == "error: camera: must be one of top, perspective, follow:<robot> (got 'side')\n"


def test_render_shows_a_running_simulations_state(env1) -> None:
    import mujoco

    scene = build_scene(env1, with_rays=False)
    data = scene.make_data()
    adr = scene.index.qpos_adr[0]
    data.qpos[adr : adr + 2] = [50.0, 90.0]  # move robot1 to the top middle
    mujoco.mj_forward(scene.model, data)
    img = render_image(scene, camera="top", width=200, height=200, data=data)
    col, row = top_view_pixels(env1, np.array([[50.0, 90.0]]), 200, 200)[0].astype(int)
    assert _close_to(img[row - 2 : row + 3, col - 2 : col + 3], rgba01(robot_rgb(0)), tol=110).any()
    sc, sr = top_view_pixels(env1, np.array([env1.robots[0].start]), 200, 200)[0].astype(int)
    assert not _close_to(img[sr - 1 : sr + 2, sc - 1 : sc + 2], rgba01(robot_rgb(0)), tol=110).any()
    with pytest.raises(InputError, match="data"):
        render_image(scene, data=data, time=1.0)


def test_renders_headless_even_when_mujoco_was_imported_first(tmp_path) -> None:
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM")}
    code = (
        "import mujoco\n"  # picks GLFW: no MUJOCO_GL yet
        "from sim.viz.renderer import render_snapshot\n"
        f"render_snapshot('thesis-env1', {str(tmp_path / 'x.png')!r}, width=64, height=48)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert load_png(tmp_path / "x.png").shape == (48, 64, 3)
