"""The recording in rerun's real web viewer: headless Chromium with software WebGL, checked by pixels.

One small trial (three robots: a head-on swap that switches the thesis' avoidance on, and one
robot driven into a pallet too low for its rangefinders, so it makes contact) is recorded,
served by ``rerun --serve-web`` and opened in Debian's Chromium through playwright. Layout
varies with fonts and versions, so the checks are colour fractions with tolerances, never
whole-image diffs: the map's floor, shelf and wall colours are in view and whole, every
robot's colour shows, nothing crashed, the console holds no error except blocked network
fetches, and after pausing and typing a time each robot's marker sits where its recorded
pose maps; the convergence tab draws a line per robot. Screenshots go to tests/artifacts/
(gitignored) for a person to look at.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"
VIEWPORT = (1280, 800)
CHROMIUM_ARGS = [
    "--use-angle=swiftshader",  # WebGPU finds no adapter here; WebGL2 on SwiftShader works
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ALLOWED_CONSOLE_ERRORS = ("Failed to load resource: net::ERR_", "TypeError: Failed to fetch")
"""Blocked network fetches (the viewer asks the internet for fonts, news and analytics)."""
SETTLE_TIMEOUT_S = 150.0
SCREENSHOT_TIMEOUT_MS = 120_000
"""Software rendering on a busy 2-core machine: a screenshot can take tens of seconds."""
CHOSEN_TIME_S = 3.0

EVENTS = {
    "name": "viewer-events",
    "world": {"width": 24, "height": 12},
    "obstacles": [
        {"kind": "box", "name": "rack-south", "min": [10, 0], "max": [14, 4.5]},
        {"kind": "box", "name": "rack-north", "min": [10, 8], "max": [14, 12]},
        {"kind": "box", "name": "pallet", "min": [7.5, 1.0], "max": [8.5, 3.0], "height": 0.15},
    ],
    "robots": [
        {"name": "a", "start": [3, 6], "goal": [21, 6]},
        {"name": "b", "start": [21, 6.2], "goal": [3, 6.2]},
        {"name": "c", "start": [6, 2], "goal": [11.5, 5]},
    ],
}
"""a and b meet head-on in the gap between the racks (thesis avoidance: both turn away); c's
path runs straight over a 15 cm pallet, under its rays (25 cm up): it touches and stops.
(The default yield mode guards against shelves from the map, so it never touches the pallet.)"""


def _skip_reason() -> str | None:
    if not CHROMIUM.exists():
        return f"{CHROMIUM} not installed (.ci/run installs Debian's chromium; apt-get install -y chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install -e '.[test]')"
    return None


if _skip_reason():
    pytest.skip(_skip_reason(), allow_module_level=True)


# --------------------------------------------------------------------------- the trial


@pytest.fixture(scope="module")
def trial(tmp_path_factory):
    """The recorded events trial: (scenario, .rrd path, events text)."""
    from epso.planners import plan as make_plan
    from epso.scenario import scenario_from_dict
    from sim.recording import TrialRecorder
    from sim.trial import run_settings, run_trial

    scenario = scenario_from_dict(EVENTS)
    plan = make_plan(scenario, "epso", 0)
    straight = np.array([[6.0, 2.0], [11.0, 2.0]])  # c: over the pallet, as the planner never would
    robots = list(plan.robots)
    robots[2] = dataclasses.replace(robots[2], waypoints=straight, path=np.linspace(straight[0], straight[1], 26))
    for k, line in ((0, [[3.0, 6.0], [21.0, 6.0]]), (1, [[21.0, 6.2], [3.0, 6.2]])):  # a, b: head-on
        line = np.array(line)
        robots[k] = dataclasses.replace(robots[k], waypoints=line, path=np.linspace(line[0], line[1], 37),
                                        reached_goal=True)  # fmt: skip
    plan = dataclasses.replace(plan, robots=tuple(robots))
    path = tmp_path_factory.mktemp("viewer") / "trial.rrd"
    events: list[str] = []

    class Events(TrialRecorder):
        def on_event(self, step, sim_time, text, level="INFO"):  # noqa: ANN001
            events.append(text)
            super().on_event(step, sim_time, text, level)

    with Events(path) as rec:
        # c's path ends 3 m short of its goal, at the pallet: drive it anyway (the trial would not)
        run_trial(scenario, "epso", 0,
                  settings=run_settings(time_limit_s=30.0, stuck_time_s=4.0, avoidance="thesis", drive_anyway=True),
                  plan=plan, observer=rec)  # fmt: skip
    return scenario, path, events


def test_the_trial_has_avoidance_and_contact_events(trial):
    _, _, events = trial
    assert any("avoidance" in e and e.endswith(" on") for e in events), events
    assert any("contact with a shelf" in e for e in events), events


# --------------------------------------------------------------------------- the viewer


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclasses.dataclass
class Viewer:
    page: object
    console: list
    t0: float

    def shot(self) -> np.ndarray:
        from io import BytesIO

        from PIL import Image

        return np.asarray(Image.open(BytesIO(self.page.screenshot(timeout=SCREENSHOT_TIMEOUT_MS))).convert("RGB"))

    def settle(self, name: str, timeout: float = SETTLE_TIMEOUT_S) -> np.ndarray:
        """Screenshots 2 s apart until two are identical; saved as tests/artifacts/NAME.png."""
        deadline = time.monotonic() + timeout
        prev = None
        while True:
            time.sleep(2.0)
            png = self.page.screenshot(timeout=SCREENSHOT_TIMEOUT_MS)
            if png == prev or time.monotonic() > deadline:
                break
            prev = png
        ARTIFACTS.mkdir(exist_ok=True)
        (ARTIFACTS / f"{name}.png").write_bytes(png)
        assert png == prev, f"viewer did not settle in {timeout:.0f} s (see {ARTIFACTS / name}.png)"
        return self.shot()


@pytest.fixture(scope="module")
def viewer(trial):
    """rerun --serve-web on free ports (own process group) and Chromium on its web viewer."""
    from playwright.sync_api import sync_playwright

    _, rrd, _ = trial
    grpc, web = _free_port(), _free_port()
    rerun = Path(sys.executable).with_name("rerun")
    server = subprocess.Popen(
        [str(rerun), "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc), "--web-viewer-port", str(web),
         str(rrd)],
        start_new_session=True,  # the wrapper spawns a binary that would keep the ports: kill the group
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        _wait_for_port(web, 30.0)
        with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
            context = p.chromium.launch_persistent_context(
                profile, executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True,
                viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]},
            )  # fmt: skip
            page = context.new_page()
            console: list = []
            page.on("console", lambda m: console.append((m.type, m.text)))
            page.on("pageerror", lambda e: console.append(("error", f"page error: {e}")))
            t0 = time.monotonic()
            page.goto(f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy")
            page.wait_for_selector("canvas", timeout=60_000)
            yield Viewer(page, console, t0)
            context.close()
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)


def _wait_for_port(port: int, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            return
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"rerun --serve-web did not open port {port} in {timeout:.0f} s")


@pytest.fixture(scope="module")
def loaded(viewer):
    """The settled first view (the recording opens at its end), once the map has arrived: on a
    loaded machine two identical screenshots 2 s apart can both be the empty viewer."""
    from epso.palette import FLOOR_RGB

    deadline = time.monotonic() + SETTLE_TIMEOUT_S
    while _near(_map_panel(viewer.shot()), FLOOR_RGB[0], 8).mean() < 0.01 and time.monotonic() < deadline:
        time.sleep(2.0)
    return viewer.settle("viewer-loaded")


# --------------------------------------------------------------------------- colours


def _near(img: np.ndarray, rgb, tol: float) -> np.ndarray:
    return np.linalg.norm(img.astype(float) - np.asarray(rgb, dtype=float), axis=-1) < tol


def _near_tint(img: np.ndarray, rgb, tol: float, max_white: float = 0.5) -> np.ndarray:
    """Pixels within ``tol`` of ``rgb`` mixed with up to ``max_white`` white (translucent fills)."""
    c = np.asarray(rgb, dtype=float)
    d = 255.0 - c
    x = img.astype(float) - c
    f = np.clip((x @ d) / (d @ d), 0.0, max_white)
    return np.linalg.norm(x - f[..., None] * d, axis=-1) < tol


PANEL_TOP = 64
"""Rows above this hold the top bar and the map view's title bar."""


def _map_panel(img: np.ndarray) -> np.ndarray:
    """The left 3/5 of the window below the view's title bar, above the time row: the map."""
    h, w = img.shape[:2]
    return img[PANEL_TOP : h - 30, : int(0.6 * w) - 4]


def _floor_box(panel: np.ndarray) -> tuple[int, int, int, int]:
    """Pixel bounds (col0, row0, col1, row1) of the floor colour in the map panel."""
    from epso.palette import FLOOR_RGB

    floor = _near(panel, FLOOR_RGB[0], 6)
    # eroded by a pixel: a wall's anti-aliased outer edge over the white page blends to the
    # floor's grey in a one-pixel line, which is not floor
    floor = floor & np.roll(floor, 1, 0) & np.roll(floor, -1, 0) & np.roll(floor, 1, 1) & np.roll(floor, -1, 1)
    cols = np.nonzero(floor.sum(axis=0) >= 20)[0]  # columns and rows the floor really spans
    rows = np.nonzero(floor.sum(axis=1) >= 20)[0]
    return int(cols.min()) - 1, int(rows.min()) - 1, int(cols.max()) + 2, int(rows.max()) + 2


def test_viewer_did_not_crash_and_logged_no_errors(viewer, loaded):
    text = viewer.page.inner_text("body").lower()
    assert "crash" not in text
    errors = [m for kind, m in viewer.console if kind == "error" and not m.startswith(ALLOWED_CONSOLE_ERRORS)]
    assert not errors, errors
    assert loaded.std() > 10  # not a blank page


def test_floor_shelves_walls_and_every_robot_colour_show(trial, loaded):
    from epso.palette import FLOOR_RGB, SHELF_RGB, WALL_RGB, robot_rgb

    scenario, _, _ = trial
    panel = _map_panel(loaded)
    assert _near(panel, FLOOR_RGB[0], 8).mean() > 0.05
    assert _near(panel, SHELF_RGB, 8).mean() > 0.005
    assert _near(panel, WALL_RGB, 8).mean() > 0.005
    for i, robot in enumerate(scenario.robots):
        assert _near(panel, robot_rgb(i), 30).sum() >= 30, f"{robot.name}: colour {robot_rgb(i)} not in the map"


def test_whole_map_is_in_view(trial, loaded):
    """What was seen 2: no wall or edge shelf cut off, and the floor has the map's shape."""
    from epso.palette import WALL_RGB

    scenario, _, _ = trial
    panel = _map_panel(loaded)
    c0, r0, c1, r1 = _floor_box(panel)
    rows, cols = np.nonzero(_near(panel, WALL_RGB, 8))
    margin = 4
    assert cols.min() > margin and rows.min() > margin
    assert cols.max() < panel.shape[1] - margin and rows.max() < panel.shape[0] - margin
    assert cols.min() < c0 and cols.max() > c1 and rows.min() < r0 and rows.max() > r1  # walls on all four sides
    t = scenario.world.wall_thickness
    inner = (scenario.world.width - 2 * t) / (scenario.world.height - 2 * t)
    assert (c1 - c0) / (r1 - r0) == pytest.approx(inner, rel=0.04)


# --------------------------------------------------------------------------- a chosen time


def _poses_at(rrd: Path, robots, t: float) -> np.ndarray:
    """(R, 3) recorded translation of each robot at sim time ``t`` (latest at or before)."""
    from rerun.chunk import RrdReader

    out = []
    store = RrdReader(rrd).store()
    chunks = list(store.stream())
    for robot in robots:
        times, xyz = [], []
        for chunk in chunks:
            if chunk.entity_path != f"/world/{robot.name}/pose" or chunk.is_static:
                continue
            batch = chunk.to_record_batch()
            times.append(np.asarray(batch.column("sim_time").cast("int64").to_numpy()) / 1e9)
            values = batch.column("Transform3D:translation").flatten().flatten()
            xyz.append(np.asarray(values.to_numpy()).reshape(-1, 3))
        times_a, xyz_a = np.concatenate(times), np.concatenate(xyz)
        order = np.argsort(times_a)
        k = np.searchsorted(times_a[order], t + 1e-9) - 1
        out.append(xyz_a[order][k])
    return np.array(out)


def _pixel(scenario, box: tuple[int, int, int, int], xyz: np.ndarray) -> np.ndarray:
    """Where a world point maps in the map panel: the floor box gives scale and centre at
    z = 0; a point higher up is farther out by d / (d - z) (the camera is d above the floor)."""
    from sim.recording.blueprint import camera_height

    w, h, t = scenario.world.width, scenario.world.height, scenario.world.wall_thickness
    c0, r0, c1, r1 = box
    px_per_m = (c1 - c0) / (w - 2 * t)
    centre = np.array([(c0 + c1) / 2, (r0 + r1) / 2])
    d = camera_height(w, h)
    k = d / (d - xyz[2])
    return centre + px_per_m * k * np.array([xyz[0] - w / 2, -(xyz[1] - h / 2)])


def _colour_near(panel: np.ndarray, rgb, at: np.ndarray, radius: float = 9.0) -> tuple[int, np.ndarray]:
    """Pixels of colour ``rgb`` within ``radius`` of ``at``, and their centroid."""
    rows, cols = np.mgrid[: panel.shape[0], : panel.shape[1]]
    disc = (cols - at[0]) ** 2 + (rows - at[1]) ** 2 <= radius**2
    hit = disc & _near(panel, rgb, 45)
    if not hit.any():
        return 0, np.array([np.nan, np.nan])
    return int(hit.sum()), np.array([cols[hit].mean(), rows[hit].mean()])


def test_at_a_typed_time_each_robot_sits_where_its_recorded_pose_maps(trial, viewer, loaded):
    from epso.palette import robot_rgb
    from sim.recording.scene import ROBOT_HEIGHT

    scenario, rrd, _ = trial
    w, h = VIEWPORT
    marker = np.array([0.0, 0.0, ROBOT_HEIGHT])
    end = _poses_at(rrd, scenario.robots, 1e9) + marker
    chosen = _poses_at(rrd, scenario.robots, CHOSEN_TIME_S) + marker
    moved = [i for i in range(len(end)) if np.linalg.norm(end[i, :2] - chosen[i, :2]) > 3.0]
    assert moved, "pick a time at which some robot is away from where it ends"

    before = _map_panel(loaded)
    box = _floor_box(before)
    for i in range(len(end)):
        count, _ = _colour_near(before, robot_rgb(i), _pixel(scenario, box, end[i]))
        assert count >= 25, f"{scenario.robots[i].name}: no marker at its final pose when loaded"

    viewer.page.mouse.click(27, h - 14)  # pause (the play/pause button of the time row)
    time.sleep(1.0)
    viewer.page.mouse.click(w - 100, h - 14)  # the current-time field: click to edit
    time.sleep(1.0)
    viewer.page.keyboard.press("Control+A")
    viewer.page.keyboard.type(f"+{CHOSEN_TIME_S:.3f}s")
    viewer.page.keyboard.press("Enter")
    after = _map_panel(viewer.settle("viewer-at-chosen-time"))
    box = _floor_box(after)
    for i, robot in enumerate(scenario.robots):
        at = _pixel(scenario, box, chosen[i])
        count, centroid = _colour_near(after, robot_rgb(i), at)
        assert count >= 25, f"{robot.name}: no marker near pixel {at.round(1)} (pose {chosen[i, :2]})"
        assert np.linalg.norm(centroid - at) <= 4.0, f"{robot.name}: marker at {centroid} vs pose pixel {at}"
    from sim.recording.style import ray_color

    rays = [int(_near(after, ray_color(i), 25).sum()) for i in range(len(scenario.robots))]
    assert max(rays) >= 15, f"no rangefinder rays visible at {CHOSEN_TIME_S} s ({rays} px per robot)"
    for i in moved:  # the marker arrived there with the time change (only the path was there before)
        at = _pixel(scenario, box, chosen[i])
        now, _ = _colour_near(after, robot_rgb(i), at)
        was, _ = _colour_near(before, robot_rgb(i), at)
        assert now >= was + 20, f"{scenario.robots[i].name}: {was} -> {now} px of its colour at its pose pixel"


def test_convergence_tab_shows_lines_in_robot_colours(trial, viewer, loaded):
    """What was seen 1: the planner tab is not empty on the trial's own timeline; issue 23 item
    16: each robot's best fitness per step is a line (near-flat bars told a user little)."""
    from epso.palette import robot_rgb

    scenario, _, _ = trial
    w, _ = VIEWPORT
    viewer.page.mouse.click(int(0.6 * w) + 190, 50)  # the "planner convergence" tab title
    img = viewer.settle("viewer-convergence")
    side = img[PANEL_TOP:600, int(0.6 * w) :]
    for i, robot in enumerate(scenario.robots):
        line = _near(side, robot_rgb(i), 40).sum()
        assert line > 60, f"{robot.name}: no convergence line in its colour ({line} px)"
