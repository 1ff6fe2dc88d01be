"""Numbers in the docs come from the code: the scripts that write docs tables fail with ``--check``
when the page and the code disagree (the slower ones, scripts/studies/readings_study.py and
scripts/studies/thesis_calibration.py, have the same ``--check`` and are run by hand; docs/planners.md says so)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

from epso.paths import ROOT


def _script(name: str):  # noqa: ANN202
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / "studies" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_table_4_2_in_the_docs_is_the_codes(tmp_path, monkeypatch) -> None:
    mod = _script("table_4_2")
    assert mod.main(["--check"]) == 0
    page = tmp_path / "planners.md"  # and a page that disagrees fails
    page.write_text(mod.DOC.read_text().replace("| 20 | 9/14/3 |", "| 20 | 9/14/4 |"))
    monkeypatch.setattr(mod, "DOC", page)
    assert mod.main(["--check"]) == 1


def _docblock():  # noqa: ANN202
    return _script("docblock")


STUDIES_WITH_A_BLOCK = ("table_4_2", "readings_study", "twin_energy", "coordination_table", "timestep_study",
                        "generalisation_summary", "swarm_readings", "adg_floors")


@pytest.mark.parametrize("name", STUDIES_WITH_A_BLOCK)
def test_every_study_that_feeds_a_page_finds_its_block(name: str) -> None:
    mod = _script(name)
    assert _docblock().has_markers(mod.DOC, mod.BEGIN, mod.END), f"{mod.DOC}: no {mod.BEGIN} block"
    assert _docblock().block_lines(mod.DOC, mod.BEGIN, mod.END), f"{mod.DOC}: the {mod.BEGIN} block is empty"


def test_every_study_has_a_check_mode() -> None:
    """Each script under scripts/studies/ (docblock is their module) answers --check (issue 21 item 6)."""
    studies = sorted(p for p in (ROOT / "scripts" / "studies").glob("*.py") if p.stem != "docblock")
    helps = {p.name: subprocess.run([sys.executable, str(p), "--help"], capture_output=True, text=True, timeout=120,
                                    cwd=ROOT) for p in studies}
    missing = [name for name, proc in helps.items() if proc.returncode != 0 or "--check" not in proc.stdout]
    assert len(studies) >= 8 and not missing, missing


def _page(tmp_path, rows: list[str]):  # noqa: ANN202
    page = tmp_path / "page.md"
    page.write_text("intro\n<!-- b -->\n| k | v | t |\n| --- | --- | --- |\n" + "\n".join(rows) + "\n<!-- e -->\nend\n")
    return page


HEAD = ["| k | v | t |", "| --- | --- | --- |"]
ROWS = ["| a | 1 | 0.5 s |", "| b | 2 | 0.7 s |", "| c | 3 | 0.1 s |"]


def _key(row: str) -> str:
    return row.split("|")[1].strip()


def test_rows_check_skips_measured_cells_and_checks_a_partial_run(tmp_path) -> None:
    db = _docblock()
    page = _page(tmp_path, ROWS)
    same = db.same_but((2,))
    timed = ["| a | 1 | 9.9 s |", "| b | 2 | 0.1 s |", "| c | 3 | 4.0 s |"]
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, timed, True, "t", key=_key, same=same) == 0
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, timed, True, "t", key=_key) == 1
    partial = ["| b | 2 | 0.7 s |"]
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, partial, True, "t", key=_key,
                                  complete=False) == 0
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, partial, True, "t", key=_key) == 1
    wrong = ["| b | 5 | 0.7 s |"]
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, wrong, True, "t", key=_key, same=same,
                                  complete=False) == 1
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", ["| other |"], ROWS, True, "t", key=_key) == 1


def test_rows_write_replaces_the_rows_made_in_place_and_keeps_the_rest(tmp_path) -> None:
    db = _docblock()
    page = _page(tmp_path, ROWS)
    made = ["| d | 4 | 1 s |", "| b | 20 | 1 s |"]
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, made, False, "t", key=_key,
                                  complete=False) == 0
    assert db.block_lines(page, "<!-- b -->", "<!-- e -->") == [*HEAD, ROWS[0], made[1], ROWS[2], made[0]]
    assert page.read_text().startswith("intro\n<!-- b -->\n") and page.read_text().endswith("<!-- e -->\nend\n")
    assert db.write_or_check_rows(page, "<!-- b -->", "<!-- e -->", HEAD, made, False, "t", key=_key) == 0
    assert db.block_lines(page, "<!-- b -->", "<!-- e -->") == [*HEAD, *made]
    assert db.write_or_check_rows(tmp_path / "page.md", "<!-- x -->", "<!-- y -->", HEAD, made, True, "t",
                                  key=_key) == 2


def test_generalisation_summary_writes_and_checks_a_stores_table(tmp_path, monkeypatch, capsys) -> None:
    """A real (plan-only) sweep store of two floors x two seeds: --write puts its table on a page, --check holds it."""
    from sim.sweep.executor import ExecutorOptions
    from sim.sweep.expand import expand
    from sim.sweep.runner import run_sweep
    from sim.sweep.schema import load_sweep

    sweep = tmp_path / "gen.yaml"
    sweep.write_text("name: gen\nblocks:\n  - name: floors\n    families: [{family: clutter, floor_seeds: 2, "
                     "params: {robots: 2}}]\n    planners: [mpso]\n    seeds: 2\n    dynamics: [plan]\n")
    run_sweep(expand(load_sweep(sweep)), tmp_path / "out", sweep_name="gen", options=ExecutorOptions(workers=1),
              progress=False)
    mod = _script("generalisation_summary")
    page = tmp_path / "generate.md"
    page.write_text(f"text\n{mod.BEGIN}\n{mod.END}\nmore\n")
    monkeypatch.setattr(mod, "DOC", page)
    assert mod.main([str(tmp_path / "out"), "--check"]) == 1  # the empty block is not the store's
    assert mod.main([str(tmp_path / "out"), "--write"]) == 0
    rows = _docblock().block_lines(page, mod.BEGIN, mod.END)
    assert rows[:2] == mod.HEADER and len(rows) == 3 and rows[2].startswith("| floors | mpso | ")
    assert rows[2].count(" m |") == 2  # spreads across floors and across seeds, in metres
    assert mod.main([str(tmp_path / "out"), "--check"]) == 0
    page.write_text(page.read_text().replace("| floors | mpso | ", "| floors | mpso | 9"))
    assert mod.main([str(tmp_path / "out"), "--check"]) == 1
    assert "the generalisation table differs" in capsys.readouterr().out
