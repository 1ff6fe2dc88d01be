"""Issue 25's "Done when" lines that the real benchmark files show: `epso-sim import movingai` on the
four MovingAI warehouse maps and random-32-32-20 writes a scenario that `epso-sim validate` accepts
(<= 600 boxes for warehouse-10-20-10-2-1), and SMART's public example plan (random-32-32-20, 50 agents)
executes under MuJoCo with the ADG: success, 0 robot and 0 shelf contacts, also with --delays 0.05,3.
The two MuJoCo trials take about 15-25 CPU-s each: slow-marked."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from epso.mapf import grid_of, parse_map
from epso.scenario import load_scenario
from sim.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "movingai"

MAPS = {  # name: (H, W, free cells as movingai.com/benchmarks/mapf lists them, boxes at most)
    "warehouse-10-20-10-2-1": (63, 161, 5699, 600),
    "warehouse-10-20-10-2-2": (84, 170, 9776, 600),
    "warehouse-20-40-10-2-1": (123, 321, 22599, 1000),
    "warehouse-20-40-10-2-2": (164, 340, 38756, 1000),
    "random-32-32-20": (32, 32, 819, 200),
}


def scen_for(name: str, tmp: Path, n: int = 40) -> Path:
    """The shipped random-1 scenario, or (maps shipped without one) a .scen of our own in the same
    format: the first n free cells in row-major order sent to the last n, reversed."""
    shipped = DATA / f"{name}-random-1.scen"
    if shipped.is_file():
        return shipped
    blocked = parse_map((DATA / f"{name}.map").read_text(), name)
    H, W = blocked.shape
    free = [(x, y) for y in range(H) for x in range(W) if not blocked[y, x]]
    lines = [f"0\t{name}.map\t{W}\t{H}\t{sx}\t{sy}\t{gx}\t{gy}\t0" for (sx, sy), (gx, gy)
             in zip(free[:n], free[-n:][::-1], strict=True)]
    path = tmp / f"{name}.scen"
    path.write_text("version 1\n" + "\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("name", list(MAPS))
def test_import_movingai_then_validate(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    H, W, free, most = MAPS[name]
    out = tmp_path / "floor.yaml"
    code = main(["import", "movingai", str(DATA / f"{name}.map"), "--scen", str(scen_for(name, tmp_path)),
                 "--agents", "40", "-o", str(out)])
    assert code == 0, capsys.readouterr().err
    assert main(["validate", str(out)]) == 0, capsys.readouterr().err
    assert capsys.readouterr().out.strip().endswith("ok")
    sc = load_scenario(out)
    assert len(sc.robots) == 40 and (sc.world.width, sc.world.height) == (W, H)
    assert len(sc.obstacles) <= most
    grid = grid_of(sc)  # the boxes give back the map exactly
    assert grid.blocked.shape == (H, W) and int((~grid.blocked).sum()) == free
    assert (grid.blocked == parse_map((DATA / f"{name}.map").read_text(), name)).all()
    assert "ODC-By" in out.read_text().splitlines()[1]  # the attribution travels with the floor


@pytest.mark.slow
@pytest.mark.parametrize("delays", [None, "0.05,3"])
def test_smart_example_under_adg(tmp_path: Path, delays: str | None, capsys: pytest.CaptureFixture[str]) -> None:
    floor = tmp_path / "floor.yaml"
    assert main(["import", "movingai", str(DATA / "random-32-32-20.map"), "--scen",
                 str(DATA / "random-32-32-20-random-1.scen"), "--agents", "50", "-o", str(floor)]) == 0
    args = ["trial", str(floor), "--plan-file", str(DATA / "example_paths_xy.txt"), "--plan-format", "smart",
            "--execution", "adg", "--out", str(tmp_path / "run")]
    code = main(args + (["--delays", delays] if delays else []))
    assert code == 0, capsys.readouterr().err
    d = json.loads((tmp_path / "run" / "result.json").read_text())
    assert d["status"] == "success" and d["execution"]["goals_reached"] == 50
    assert sum(r["robot_contacts"] for r in d["robots"]) == 0
    assert sum(r["shelf_contacts"] for r in d["robots"]) == 0
    assert d["execution"]["plan_makespan_steps"] == 48
    assert d["parameters"]["execution"]["mode"] == "adg"
    if delays:
        assert d["parameters"]["execution"]["stalls"] > 0
