"""Scenario loading: every validation rule rejects a bad file with a message naming the field."""

import copy
import math
from pathlib import Path

import pytest
import yaml

from epso.errors import InputError, ScenarioError
from epso.scenario import builtin_scenarios, load_scenario, parse_scenario

GOOD = {
    "name": "small-test",
    "world": {"width": 20, "height": 10, "walls": True, "wall_thickness": 0.5},
    "obstacles": [
        {"kind": "box", "name": "shelf", "min": [8, 2], "max": [12, 8]},
        {"kind": "circle", "name": "drum", "center": [16, 5], "radius": 1.0},
    ],
    "robots": [
        {"name": "a", "start": [2, 5], "goal": [18, 2]},
        {"name": "b", "start": [2, 8], "goal": [18, 8], "heading_deg": 90},
    ],
}


def write(tmp_path: Path, data: object, name: str = "scene.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data), encoding="utf-8")
    return path


def variant(**changes: object) -> dict:
    """GOOD with dotted-path replacements, e.g. variant(**{"robots.1.start": [0, 0]})."""
    data = copy.deepcopy(GOOD)
    for dotted, value in changes.items():
        *parents, last = dotted.split(".")
        node = data
        for p in parents:
            node = node[int(p)] if p.isdigit() else node[p]
        if value is DELETE:
            del node[int(last) if last.isdigit() else last]
        elif last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value
    return data


DELETE = object()


def test_good_file_loads(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, GOOD))
    assert s.name == "small-test"
    assert [r.name for r in s.robots] == ["a", "b"]
    assert math.isclose(s.robots[1].heading, math.pi / 2)
    # Default heading faces the goal.
    assert math.isclose(s.robots[0].heading, math.atan2(2 - 5, 18 - 2))
    assert s.is_occupied([[10, 5], [16, 5], [5, 5], [0.2, 5]]).tolist() == [True, True, False, True]
    assert s.clearance([[5, 5]])[0] == pytest.approx(3.0)  # 3 m to the shelf's left face
    assert s.clearance([[10, 5]])[0] == 0.0


@pytest.mark.parametrize("name", ["thesis-env1", "thesis-env2", "thesis-env3"])
def test_builtins_load(name: str) -> None:
    assert name in builtin_scenarios()
    s = load_scenario(name)
    assert s.world.width == 100 and len(s.robots) == 3


BAD_CASES = [
    # (description, data, text expected in the message)
    ("unknown top key", variant(colour="red"), "colour: unknown key"),
    ("unknown world key", variant(**{"world.depth": 3}), "world.depth: unknown key"),
    ("unknown robot key", variant(**{"robots.0.speed": 3}), "robots[0].speed: unknown key"),
    ("unknown obstacle key", variant(**{"obstacles.0.colour": "x"}), "obstacles[0].colour: unknown key"),
    ("missing name", variant(name=DELETE), "name: Field required"),
    ("bad name", variant(name="Has Spaces"), "name:"),
    ("negative width", variant(**{"world.width": -5}), "world.width"),
    ("zero height", variant(**{"world.height": 0}), "world.height"),
    ("huge world", variant(**{"world.width": 1e9}), "world.width"),
    ("nan width", variant(**{"world.width": float("nan")}), "world.width"),
    ("infinite start", variant(**{"robots.0.start": [float("inf"), 2]}), "robots[0].start"),
    ("nan goal", variant(**{"robots.1.goal": [3, float("nan")]}), "robots[1].goal"),
    ("start wrong length", variant(**{"robots.0.start": [1, 2, 3]}), "robots[0].start"),
    ("start not numbers", variant(**{"robots.0.start": "here"}), "robots[0].start"),
    ("unknown obstacle kind", variant(**{"obstacles.0.kind": "cone"}), "obstacles[0]"),
    ("box min above max", variant(**{"obstacles.0.max": [7, 8]}), "obstacles[0].max"),
    ("box outside world", variant(**{"obstacles.0.max": [25, 8]}), "obstacles[0].max"),
    ("circle outside world", variant(**{"obstacles.1.center": [19.5, 5]}), "obstacles[1].center"),
    ("negative radius", variant(**{"obstacles.1.radius": -1}), "obstacles[1].radius"),
    ("duplicate robot", variant(**{"robots.1.name": "a"}), "robots[1].name: duplicate"),
    ("no robots", variant(robots=[]), "robots"),
    ("too many robots", variant(robots=[{"name": f"r{i}", "start": [2, 5], "goal": [18, 2]} for i in range(17)]),
     "robots"),
    ("start outside world", variant(**{"robots.0.start": [30, 5]}), "robots[0].start: outside"),
    ("goal outside world", variant(**{"robots.1.goal": [5, -1]}), "robots[1].goal: outside"),
    ("start inside shelf", variant(**{"robots.1.start": [10, 5]}), "robots[1].start: inside an obstacle"),
    ("goal inside circle", variant(**{"robots.0.goal": [16, 5.5]}), "robots[0].goal: inside an obstacle"),
    ("start in a wall", variant(**{"robots.0.start": [0.2, 5]}), "robots[0].start: too close to the wall"),
    ("start grazing shelf", variant(**{"robots.0.start": [7.8, 5]}), "robots[0].start: within the robot radius"),
    ("unknown robot override", variant(robot={"wheels": 3}), "robot.wheels: unknown key"),
    ("bad robot override", variant(robot={"radius": -1}), "robot.radius"),
    ("robot too small", variant(robot={"radius": 0.1}), "robot.radius"),
    ("track too narrow", variant(robot={"track": 0.1}), "robot.track"),
    ("wheels too big", variant(robot={"radius": 0.3, "wheel_radius": 0.25}), "robot.wheel_radius: at most"),
    ("max below cruise", variant(robot={"cruise_speed": 2.0, "max_speed": 1.5}), "robot.max_speed"),
    ("walls fill world", variant(**{"world.wall_thickness": 6}), "world.wall_thickness"),
    ("top level list", [1, 2], "expected a mapping"),
]


@pytest.mark.parametrize(("what", "data", "expected"), BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_files_name_the_field(tmp_path: Path, what: str, data: object, expected: str) -> None:
    path = write(tmp_path, data)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert str(path) in msg, msg
    assert expected in msg, msg
    assert "\n" not in msg


def test_message_shows_bad_value(tmp_path: Path) -> None:
    path = write(tmp_path, variant(**{"robots.1.start": [10, 5]}))
    with pytest.raises(ScenarioError, match=r"got \[10(\.0)?, 5(\.0)?\]"):
        load_scenario(path)


def test_malformed_yaml_gives_line(tmp_path: Path) -> None:
    path = write(tmp_path, "name: x\nworld: {width: 10, height: [\n")
    with pytest.raises(ScenarioError, match=r"malformed YAML at line \d+"):
        load_scenario(path)


def test_unsafe_yaml_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "name: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(ScenarioError, match="malformed YAML"):
        load_scenario(path)


def test_missing_file_and_unknown_name(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        load_scenario(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match="built-ins: .*thesis-env1"):
        load_scenario("no-such-scenario")


def test_binary_file_is_an_input_error(tmp_path: Path) -> None:
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError):
        load_scenario(path)


def test_parse_from_text_names_source() -> None:
    with pytest.raises(ScenarioError, match="^mem.yaml: world: Field required"):
        parse_scenario("name: x\nrobots: []\n", source="mem.yaml")
