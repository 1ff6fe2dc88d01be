"""Generated scenarios: every guarantee on every floor (hypothesis), clear errors for impossible
parameters, byte-identical files from the same command, and a warehouse that looks like one."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from epso.errors import GenerationError, InputError, ParameterError
from epso.generate import default_config, family_names, generate, get_family, register_family
from epso.maps.reachability import unreachable_robots
from epso.scenario import Box, Scenario, load_scenario, parse_scenario
from epso.scenario.dump import dump_scenario

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "golden"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=180)


def assert_guarantees(s: Scenario, margin: float) -> None:
    """The issue's guarantees, checked here from the exact geometry (not by the generator's own checker)."""
    r = s.robot.radius
    starts = np.array([x.start for x in s.robots])
    goals = np.array([x.goal for x in s.robots])
    assert (s.signed_distance(starts) >= r + margin - 1e-9).all(), "a start is too close to an obstacle"
    assert (s.signed_distance(goals) >= r + margin - 1e-9).all(), "a goal is too close to an obstacle"
    for pts in (starts, goals):
        d = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts)) * 1e9
        assert d.min() >= 2 * r + margin - 1e-9, "two robots closer than 2 radii + margin"
    assert unreachable_robots(s, margin) == [], "a goal is not reachable for the inflated robot"
    assert dataclasses.replace(parse_scenario(dump_scenario(s)), source=None) == s, "YAML does not load back equal"


# Parameter ranges the property test draws from: the whole legal range where it is cheap, smaller
# floors where a big one would only cost raster time.
DRAWS = {
    "warehouse": {
        "width": st.floats(10, 60), "height": st.floats(10, 45), "aisle_width": st.floats(1.4, 4.0),
        "shelf_length": st.floats(2, 20), "shelf_depth": st.floats(0.5, 3), "cross_aisles": st.integers(0, 4),
        "pallets": st.integers(0, 8), "robots": st.integers(1, 16),
        "heading": st.sampled_from(["goal", "station", "random"]), "margin": st.floats(0, 1),
        "people": st.integers(0, 4), "forklifts": st.integers(0, 2),
    },
    "clutter": {
        "width": st.floats(5, 40), "height": st.floats(5, 30), "fill": st.floats(0, 0.4),
        "circle_fraction": st.floats(0, 1), "min_size": st.floats(0.2, 3), "max_size": st.floats(0.2, 6),
        "robots": st.integers(1, 16), "min_distance": st.floats(0, 30), "margin": st.floats(0, 1),
    },
    "thesis-pairs": {
        "map": st.sampled_from(["thesis-env1", "thesis-env2", "thesis-env3"]), "robots": st.integers(1, 16),
        "min_distance": st.floats(0, 120), "margin": st.sampled_from([0.0, 0.3]),
    },
    "crossing": {
        "layout": st.sampled_from(["circle", "lines"]), "robots": st.integers(2, 16), "size": st.floats(6, 60),
        "jitter": st.floats(0, 2), "pillar": st.floats(0, 10), "margin": st.floats(0, 1),
    },
}


@st.composite
def family_params(draw: st.DrawFn) -> tuple[str, int, dict]:
    family = draw(st.sampled_from(sorted(DRAWS)))
    keys = draw(st.sets(st.sampled_from(sorted(DRAWS[family]))))
    params = {k: draw(DRAWS[family][k]) for k in sorted(keys)}
    return family, draw(st.integers(0, 2**31)), params


def test_every_family_has_draws_and_a_frozen_default_config() -> None:
    assert list(family_names()) == sorted(DRAWS) == ["clutter", "crossing", "thesis-pairs", "warehouse"]
    for name in family_names():
        config = default_config(name)
        assert type(config).default_config() == config
        with pytest.raises(dataclasses.FrozenInstanceError):
            config.robots = 2  # type: ignore[misc]
        assert {f.name for f in get_family(name).params()} == set(DRAWS[name])


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(family_params())
def test_every_generated_scenario_meets_every_guarantee_or_fails_clearly(case: tuple[str, int, dict]) -> None:
    family, seed, params = case
    try:
        s = generate(family, seed, **params)
    except (ParameterError, GenerationError) as exc:
        message = str(exc)
        assert message.startswith(f"{family}: ") or message.startswith(f"generate {family} seed {seed}: ")
        assert "\n" not in message and len(message) < 400
        return
    margin = params.get("margin", default_config(family).margin)
    assert isinstance(s, Scenario) and s.name == f"{family}-{seed}"
    assert len(s.robots) == params.get("robots", default_config(family).robots)
    assert_guarantees(s, margin)
    assert dump_scenario(generate(family, seed, **params)) == dump_scenario(s), "not deterministic"


@pytest.mark.parametrize("family", ["warehouse", "clutter", "thesis-pairs", "crossing"])
def test_defaults_generate_for_several_seeds_and_seeds_differ(family: str) -> None:
    texts = set()
    for seed in range(3):
        s = generate(family, seed)
        assert_guarantees(s, default_config(family).margin)
        texts.add(dump_scenario(s).split("\n", 3)[3])  # body after name and description
    assert len(texts) == 3


@pytest.mark.parametrize(
    "family, params, words",
    [
        ("warehouse", {"width": 10, "height": 10, "robots": 16}, ["warehouse: robots: 16 robots", "room for"]),
        ("warehouse", {"width": 12, "shelf_length": 10}, ["warehouse: shelf_length:", "need"]),
        ("warehouse", {"aisle_width": 1.5}, ["warehouse: pallets:", "pallets=0"]),
        ("crossing", {"size": 6, "robots": 16}, ["crossing: robots: 16 robots on a circle", "apart"]),
        ("clutter", {"fill": 0.4, "max_size": 1.0}, ["clutter: fill: reached"]),
        ("clutter", {"width": 6, "height": 6, "fill": 0, "robots": 16}, ["clutter: robots: 16 pairs", "robot"]),
        ("warehouse", {"robots": 17}, ["warehouse: robots: must be between 1 and 16 (got 17)"]),
        ("warehouse", {"robots": 2.5}, ["warehouse: robots: must be a whole number"]),
        ("warehouse", {"heading": "north"}, ["warehouse: heading: must be one of goal, station, random"]),
        ("warehouse", {"robot": 3}, ["warehouse: robot: unknown parameter", "robots"]),
        ("no-such", {}, ["family: must be one of clutter, crossing, thesis-pairs, warehouse (got 'no-such')"]),
    ],
)
def test_impossible_parameters_fail_with_one_clear_error(family: str, params: dict, words: list[str]) -> None:
    with pytest.raises(InputError) as info:
        generate(family, 0, **params)
    for w in words:
        assert w in str(info.value)


def test_integral_float_robot_count_is_accepted() -> None:
    assert len(generate("crossing", 0, robots=4.0).robots) == 4


def test_bad_seed_is_refused() -> None:
    for seed in (-1, 2**63, 1.5, True):
        with pytest.raises(ParameterError, match="seed"):
            generate("crossing", seed)  # type: ignore[arg-type]


def test_register_family_adds_a_family_through_the_same_checks() -> None:
    @dataclasses.dataclass(frozen=True)
    class OneRobot:
        robots: int = 1
        margin: float = 0.3

    def build(config: OneRobot, rng: np.random.Generator, name: str) -> dict:
        x = float(rng.integers(2, 8))
        return {"name": name, "world": {"width": 10, "height": 10},
                "robots": [{"name": "r", "start": [x, 2.0], "goal": [x, 8.0]}]}

    register_family("test-one-robot", "one robot going north", OneRobot)(build)
    s = generate("test-one-robot", 5)
    assert s.name == "test-one-robot-5" and s.robots[0].start[1] == 2.0
    with pytest.raises(ValueError, match="family 'test-one-robot' is already registered"):
        register_family("test-one-robot", "again", OneRobot)(build)


@pytest.mark.parametrize("name", ["thesis-env1", "thesis-env2", "crossing-16"])
def test_dump_scenario_round_trips_builtin_files(name: str) -> None:
    s = load_scenario(name)
    back = parse_scenario(dump_scenario(s, header="a comment\nover two lines"))
    assert dataclasses.replace(back, source=None) == dataclasses.replace(s, source=None)


def test_warehouse_has_rows_aisles_cross_aisles_and_stations() -> None:
    s = generate("warehouse", 1, robots=6, cross_aisles=2, pallets=0)
    shelves = [o for o in s.obstacles if o.name.startswith("shelf-")]
    rows = sorted({o.min[1] for o in shelves})
    assert len(rows) == 6 and len(shelves) == 6 * 3  # 6 rows of 3 blocks
    assert np.allclose(np.diff(rows), 1.5 + 2.5)  # shelf depth + aisle
    picks = [o for o in s.obstacles if o.name.startswith("pick-")]
    drops = [o for o in s.obstacles if o.name.startswith("drop-")]
    assert len(picks) == len(drops) >= 6 and all(isinstance(o, Box) and o.min[0] == 0.5 for o in picks)
    assert all(o.max[0] == 39.5 for o in drops)
    for r in s.robots:  # every robot travels between the two station walls
        assert sorted([r.start[0], r.goal[0]]) == [pytest.approx(2.75, abs=0.01), pytest.approx(37.25, abs=0.01)]


# --------------------------------------------------------------------------- CLI


def test_same_command_twice_writes_identical_files(tmp_path: Path) -> None:
    args = ["generate", "warehouse", "--seed", "7", "--param", "robots=5", "--param", "heading=station"]
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    for out in (a, b):
        proc = run_cli(*args, "-o", str(out))
        assert proc.returncode == 0, proc.stderr
        assert f"wrote {out}" in proc.stdout
    assert a.read_bytes() == b.read_bytes()
    text = a.read_text()
    assert text.startswith("# generated by: epso-sim generate warehouse --seed 7 --param heading=station "
                           "--param robots=5\n")
    assert yaml.safe_load(text)["name"] == "warehouse-7"
    assert run_cli("validate", str(a)).returncode == 0
    assert text == dump_scenario(generate("warehouse", 7, robots=5, heading="station"), text.split("\n", 2)[0][2:]
                                 + "\n" + text.split("\n", 2)[1][2:])


@pytest.mark.parametrize(
    "args, words",
    [
        (["warehouse", "--seed", "0", "--param", "robots=40"], "warehouse: robots: must be between 1 and 16"),
        (["warehouse", "--seed", "0", "--param", "height=10", "--param", "robots=16"], "warehouse: robots: 16"),
        (["warehouse", "--seed", "0", "--param", "robots"], "--param: expected KEY=VALUE"),
        (["mazes", "--seed", "0"], "family: must be one of clutter, crossing, thesis-pairs, warehouse (got 'mazes')"),
        (["warehouse"], "--seed: required"),
    ],
)
def test_generate_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path: Path, args: list[str],
                                                                  words: str) -> None:
    out = tmp_path / "floor.yaml"
    proc = run_cli("generate", *args, "-o", str(out))
    assert proc.returncode == 2, proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0], proc.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_generate_checks_the_output_path_before_generating(tmp_path: Path) -> None:
    (tmp_path / "dir.yaml").mkdir()
    proc = run_cli("generate", "thesis-pairs", "--seed", "0", "-o", str(tmp_path / "dir.yaml"))
    assert proc.returncode == 2 and "is a directory" in proc.stderr
    proc = run_cli("generate", "crossing", "--seed", "0", "-o", str(tmp_path / "floor.txt"))
    assert proc.returncode == 2 and "must end in .yaml or .yml" in proc.stderr


def test_scenarios_lists_the_families_and_their_parameters() -> None:
    proc = run_cli("scenarios")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "thesis-env1" in out and "families (epso-sim generate" in out
    for family in ("warehouse", "clutter", "thesis-pairs", "crossing"):
        assert f"\n{family} " in out
    for line in ("aisle_width=2.5", "cross_aisles=2", "heading=goal", "fill=0.15", "layout=circle", "map=thesis-env1"):
        assert line in out


def _shelf_coloured(img: np.ndarray) -> np.ndarray:
    """Amber shelf pixels however lit (the rule tests/sim/viz/test_render.py uses)."""
    r, g, b = (img[..., k].astype(float) for k in range(3))
    return (r > 150) & (r - b > 90) & (g > 0.45 * r) & (g < 0.95 * r)


def _runs(mask: np.ndarray, min_len: int = 3) -> int:
    """Number of runs of True at least ``min_len`` long in a 1-D mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return int(((ends - starts) >= min_len).sum())


def test_render_of_a_generated_warehouse_matches_its_golden(tmp_path: Path, update_goldens: bool) -> None:
    from sim.viz.renderer import load_png, save_png

    floor, png = tmp_path / "floor.yaml", tmp_path / "warehouse.png"
    assert run_cli("generate", "warehouse", "--seed", "1", "--param", "robots=6", "-o", str(floor)).returncode == 0
    proc = run_cli("render", str(floor), "-o", str(png), "--width", "480", "--height", "360")
    assert proc.returncode == 0, proc.stderr
    image = load_png(png)
    golden = GOLDEN_DIR / "warehouse-seed1-top.png"
    if update_goldens:
        save_png(image, golden)
    reference = load_png(golden)
    assert reference.shape == image.shape == (360, 480, 3)
    rms = float(np.sqrt(np.mean((image.astype(float) - reference.astype(float)) ** 2)))
    assert rms <= 8.0, f"RMS {rms:.2f} from {golden} (regenerate on purpose with --update-goldens)"
    # It reads as a warehouse: down a column through the first block, 6 shelf rows with aisles
    # between them; along a shelf row, 3 blocks with 2 cross-aisles (plus the station columns).
    shelf = _shelf_coloured(image)
    s = generate("warehouse", 1, robots=6)
    from sim.scene.cameras import top_view_pixels

    block = next(o for o in s.obstacles if o.name == "shelf-1-1")
    row1 = next(o for o in s.obstacles if o.name == "shelf-3-2")
    (cx, _), = top_view_pixels(s, np.array([[block.min[0] + 0.4, 15.0]]), 480, 360).astype(int)
    (_, ry), = top_view_pixels(s, np.array([[20.0, 0.5 * (row1.min[1] + row1.max[1])]]), 480, 360).astype(int)
    assert _runs(shelf[:, cx]) == 6
    x0, = top_view_pixels(s, np.array([[4.5, 0.0]]), 480, 360)[:, 0].astype(int)
    x1, = top_view_pixels(s, np.array([[35.5, 0.0]]), 480, 360)[:, 0].astype(int)
    assert _runs(shelf[ry, x0:x1]) == 3


def test_generalisation_sweep_has_100_distinct_floors_with_3_to_8_robots() -> None:
    from epso.paths import SWEEPS_DIR
    from sim.sweep.expand import expand
    from sim.sweep.reproduce import thesis_sweep
    from sim.sweep.schema import load_sweep

    trials = expand(load_sweep(SWEEPS_DIR / "generalisation.yaml"))
    floors = {(t.spec["family"], t.spec["floor_seed"]) for t in trials}
    assert len(floors) == 100
    assert {f for f, _ in floors} == {"warehouse", "thesis-pairs"}
    assert {t.spec["family_params"]["robots"] for t in trials} == set(range(3, 9))
    assert {t.spec["dynamics"] for t in trials} == {"mujoco"}
    assert {t.spec["planner"] for t in trials} >= {"mpso", "epso", "epso-safe"}
    with_generated = {b.name for b in thesis_sweep(1, with_generated=True).blocks}
    assert {"unseen-warehouse", "unseen-thesis-pairs"} <= with_generated
