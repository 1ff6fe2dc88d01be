"""The report: its numbers equal those recomputed from the store, its figures are real PNGs,
planted claims get the verdicts they must, and bad input fails before anything is written."""

from __future__ import annotations

import json
import math
import re
import sqlite3
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from report_store import relabel, run_result, spec, write_store
from scipy import stats as sps

from epso.errors import InputError
from epso.paths import CLAIMS_DIR
from sim.report.claims import load_claims
from sim.report.figures import SIZE_PX
from sim.report.stats import summarize, wilson
from sim.report.thesis import load_reference, own_tests
from sim.report.verdicts import compare, holm, margin_tests, verdict
from sim.report.write import build_report, write_report

SEEDS = (0, 1, 2)
SCALES = {0: 0.80, 1: 0.83, 2: 0.78}
"""The planted 'better' planner: mpso's results shrunk by a different factor per seed (real spread)."""


@pytest.fixture(scope="module")
def real_rows() -> list[tuple[dict, str, dict | None]]:
    """Six real kinematic trials on thesis-env1 (mpso, epso × 3 seeds) plus one errored trial."""
    rows = []
    for planner in ("mpso", "epso"):
        for seed in SEEDS:
            r = run_result("thesis-env1", planner, seed)
            rows.append((spec("thesis-env1", planner, seed), r["status"], r))
    rows.append((spec("thesis-env1", "epso", 7), "error", None))
    return rows


def _planted(real_rows: list) -> list:
    """The real rows plus three planted planners made from mpso's rows."""
    rows = list(real_rows)
    for s, _, r in real_rows:
        if s["planner"] != "mpso":
            continue
        for name, res in (("twin", relabel(r, "twin")), ("better", relabel(r, "better", SCALES[s["seed"]])),
                          ("flaky", relabel(r, "flaky", 1.0, unreach=[0]))):
            rows.append(({**s, "planner": name}, res["status"], res))
    return rows


@pytest.fixture(scope="module")
def report_dir(real_rows: list, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store of the planted rows with its report and figures written (once for the module)."""
    d = write_store(tmp_path_factory.mktemp("report") / "study", _planted(real_rows))
    write_report(d)
    return d


def _section(md: str, title: str) -> str:
    """The text of a markdown section from its ### title to the next heading."""
    start = md.index(title)
    end = md.find("\n#", start + len(title))
    return md[start:end if end > 0 else None]


def _row(section: str, first: str) -> list[str]:
    """The cells of the table row of ``section`` whose first cell is ``first``."""
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0] == first:
            return cells
    raise AssertionError(f"no row {first!r}")


def _from_sqlite(d: Path, planner: str, field: str, robot: int, reached_only: bool) -> list[float]:
    """Values straight from the SQLite file, without the report's code."""
    con = sqlite3.connect(d / "results.sqlite")
    out = []
    for spec_text, result in con.execute("SELECT spec, result FROM trials WHERE result IS NOT NULL"):
        if json.loads(spec_text)["planner"] == planner:
            r = json.loads(result)["robots"][robot]
            clean = r["reached"] and not r["shelf_contacts"] and not r["robot_contacts"]  # reached_clean
            if clean or not reached_only:
                out.append(r[field])
    con.close()
    return out


def _expected(values: list[float], digits: int = 2) -> str:
    """mean ± std [t 95% CI] (n) computed here with numpy and scipy, as the report prints it."""
    if not values:
        return "n=0"
    x = np.array(values)
    half = sps.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x))
    m, sd, d = x.mean(), x.std(ddof=1), digits
    return f"{m:.{d}f} ± {sd:.{d}f} [{m - half:.{d}f}, {m + half:.{d}f}] (n={len(x)})"


def test_report_numbers_equal_those_recomputed_from_the_store(report_dir: Path) -> None:
    md = (report_dir / "report.md").read_text()
    assert "Produced by `epso-sim report" in md and "epso-sim sweep test.yaml --out DIR" in md
    better = _from_sqlite(report_dir, "better", "executed_length_m", 0, True)
    sec = _section(md, "### kinematic · thesis-env1 · better · yield · defaults · comparison")
    assert _row(sec, "driven length [m]")[1] == _expected(better)
    assert np.std(better, ddof=1) > 0.5  # the planted spread is really there
    con = sqlite3.connect(report_dir / "results.sqlite")  # avoidance activations: avoid_on events
    events = [sum(e["kind"] == "avoid_on" for e in json.loads(t)["robots"][0]["events"]) for (t,) in
              con.execute("SELECT result FROM trials WHERE result IS NOT NULL AND spec LIKE '%\"mpso\"%'")]
    con.close()
    sec = _section(md, "### kinematic · thesis-env1 · mpso · yield · defaults · comparison")
    assert _row(sec, "avoidance activations (events)")[1].endswith(f"(n={len(events)})")
    assert _row(sec, "avoidance activations (events)")[1].startswith(f"{np.mean(events):.2f} ±")
    for robot in (0, 1, 2):  # driven length only of robots that arrived (epso's robot1 stops on env1)
        cells = _row(_section(md, "### kinematic · thesis-env1 · epso · yield"), "driven length [m]")
        assert cells[1 + robot] == _expected(_from_sqlite(report_dir, "epso", "executed_length_m", robot, True))
    # outcome rates: k/n with the Wilson interval, errors counted
    con = sqlite3.connect(report_dir / "results.sqlite")
    flags = [json.loads(t)["robots"][0]["reached"] for (t,) in con.execute(
        "SELECT result FROM trials WHERE result IS NOT NULL AND spec LIKE '%\"flaky\"%'")]
    con.close()
    w = wilson(sum(flags), len(flags))
    flaky = [ln for ln in md.splitlines() if ln.startswith("| kinematic | thesis-env1 | flaky |")][0]
    assert f"robot1 {sum(flags)}/{len(flags)} = {w.p:.2f} [{w.lo:.2f}, {w.hi:.2f}]" in flaky
    epso = [ln for ln in md.splitlines() if ln.startswith("| kinematic | thesis-env1 | epso |")][0]
    assert "| 4 | 1 |" in epso  # 4 replicates, 1 error


def test_standard_navigation_metrics_are_report_rows_and_export_columns(report_dir: Path, tmp_path: Path) -> None:
    """Issue 26: SPL, integrated jerk and min TTC per robot are rows of the report's metric tables (equal to
    the numbers recomputed from the store) and columns of `results` (one row per robot, the stored values)."""
    md = (report_dir / "report.md").read_text()
    sec = _section(md, "### kinematic · thesis-env1 · mpso · yield · defaults · comparison")
    for label, field, digits, reached_only in (("SPL (success weighted by path length) [1]", "spl", 3, False),
                                               ("integrated linear jerk [m/s2]", "jerk_linear", 2, True),
                                               ("integrated angular jerk [rad/s2]", "jerk_angular", 2, True),
                                               ("min time-to-collision (robots) [s]", "min_ttc_s", 2, False)):
        for robot in (0, 1, 2):
            want = _from_sqlite(report_dir, "mpso", field, robot, reached_only)
            assert len(want) >= 2 and all(isinstance(v, float) and math.isfinite(v) for v in want), (field, want)
            assert _row(sec, label)[1 + robot] == _expected(want, digits), (label, robot)
    from sim.cli import main

    out = tmp_path / "rows.jsonl"
    assert main(["results", str(report_dir), "--format", "jsonl", "-o", str(out)]) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    mpso = [r for r in rows if r["planner"] == "mpso" and r["robot_index"] == 0]
    assert [r["spl"] for r in mpso] == _from_sqlite(report_dir, "mpso", "spl", 0, False)
    assert [r["min_ttc_s"] for r in mpso] == _from_sqlite(report_dir, "mpso", "min_ttc_s", 0, False)
    assert [r["jerk_linear"] for r in mpso] == _from_sqlite(report_dir, "mpso", "jerk_linear", 0, False)


def test_figures_are_nonblank_pngs_of_the_right_size(report_dir: Path) -> None:
    md = (report_dir / "report.md").read_text()
    pngs = sorted((report_dir / "figures").glob("*.png"))
    names = {p.stem for p in pngs}
    assert {"success-rates", "convergence", "errorbars-planned-length", "errorbars-driven-length-kinematic",
            "errorbars-travel-time-kinematic", "overlay-thesis-env1"} <= names
    for p in pngs:
        assert f"figures/{p.name}" in md
        im = np.asarray(Image.open(p).convert("RGB"), dtype=float)
        assert (im.shape[1], im.shape[0]) == SIZE_PX
        packed = (im[::4, ::4] @ np.array([65536.0, 256.0, 1.0])).ravel()
        assert im.std() > 10 and len(np.unique(packed)) > 50, p.name


def _claims_file(tmp_path: Path) -> Path:
    claims = [{"id": f"{c}-{m.replace('_', '-')}", "candidate": c, "baseline": "mpso", "metric": m, "better": "lower"}
              for c in ("twin", "better", "flaky") for m in ("executed_length_m", "planned_length_m")]
    p = tmp_path / "planted.yaml"
    p.write_text(yaml.safe_dump(claims))
    return p


def test_planted_claims_get_the_right_verdicts(report_dir: Path, tmp_path: Path) -> None:
    d = build_report(report_dir, claims=_claims_file(tmp_path))
    by = {}
    for t in d.claim_tests:
        by.setdefault((t.claim.candidate, t.layer), {})[t.robot] = t.verdict
    assert set(by) == {(c, la) for c in ("twin", "better", "flaky") for la in ("planned", "kinematic")}
    for layer in ("planned", "kinematic"):
        assert set(by[("twin", layer)].values()) <= {"trivial", "inconclusive"}  # identical: never holds
        assert set(by[("better", layer)].values()) <= {"holds", "inconclusive"}  # 36 tests in one family
        assert by[("flaky", layer)]["robot1"] == "undefined"  # reaches the goal less often
        assert by[("flaky", layer)]["robot2"] in {"trivial", "inconclusive"}
    # alone in its family (6 tests, both layers: they share plans) the 17-22 % better planner holds everywhere
    p = tmp_path / "better.yaml"
    p.write_text(yaml.safe_dump([c for c in yaml.safe_load(_claims_file(tmp_path).read_text())
                                 if c["candidate"] == "better"]))
    alone = build_report(report_dir, claims=p)
    assert {t.verdict for t in alone.claim_tests} == {"holds"} and len(alone.claim_tests) == 6


def test_same_distribution_holds_no_more_often_than_alpha() -> None:
    """Two samples of one distribution: 'holds' is a false positive, at most about α of the time."""
    rng = np.random.default_rng(1)
    verdicts = []
    for _ in range(200):
        a, b = rng.normal(100, 5, 5), rng.normal(100, 5, 5)
        c = compare(dict(enumerate(a)), {("b", i): v for i, v in enumerate(b)}, "lower")
        verdicts.append(verdict(c, margin_tests(c, 1.0), 1.0, 1.0))
    k = verdicts.count("holds")
    assert sps.binomtest(k, len(verdicts), 0.05, alternative="greater").pvalue > 0.01, k
    assert verdicts.count("inconclusive") > 150


def test_verdict_rules_and_margin() -> None:
    base = {i: 100.0 + i for i in range(6)}
    tiny = {i: v - 0.3 for i, v in base.items()}  # significant 0.3 m, under a 1 m margin: trivial
    big = {i: v - 5.0 + 0.1 * (i % 2) for i, v in base.items()}
    worse = {i: v + 5.0 + 0.1 * (i % 2) for i, v in base.items()}
    # better by 1.5 on average but its one-sided 95 % bound is under the 1.0 margin: not superiority
    noisy = {i: v - 1.5 + (1.0 if i % 2 else -1.0) for i, v in base.items()}
    for cand, expect in ((tiny, "trivial"), (big, "holds"), (worse, "does not hold"), (noisy, "inconclusive")):
        c = compare(cand, base, "lower")
        assert verdict(c, margin_tests(c, 1.0), 1.0, 1.0) == expect
    c = compare(noisy, base, "lower")
    assert c.delta == pytest.approx(1.5) and c.p_better < 0.05  # the old rule (significant vs 0, point > margin)
    assert margin_tests(c, 1.0).superior == pytest.approx(sps.t.sf(0.5 / (c.se), 5))  # H0: Δ ≤ δ
    c = compare(big, base, "lower")
    assert verdict(c, margin_tests(c, 1.0), 0.8, 1.0) == "undefined"
    same = compare({i: 80.0 + 1e-8 * i for i in range(3)}, {i: 80.0 for i in range(3)}, "lower")
    assert (same.test, same.delta, same.p_better) == ("exact", 0.0, 1.0)  # rounding is not a difference
    assert c.test == "paired" and c.n_pairs == 6 and c.delta == pytest.approx(4.95)
    higher = compare({i: -v for i, v in big.items()}, {i: -v for i, v in base.items()}, "higher")
    assert higher.delta == pytest.approx(4.95) and higher.p_better < 0.05  # -x higher is x lower


def test_holm_and_wilson_against_known_values() -> None:
    assert holm([0.01, 0.04, 0.03, float("nan")])[:3] == pytest.approx([0.03, 0.06, 0.06])
    assert math.isnan(holm([0.01, float("nan")])[1])
    w = wilson(5, 10)
    assert (w.lo, w.hi) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    s = summarize([1.0, 2.0, 3.0])
    assert (s.mean, s.std, s.lo, s.hi) == pytest.approx((2.0, 1.0, 2 - 2.4842, 2 + 2.4842), abs=1e-4)
    assert summarize([4.0, 4.0]).zero_spread and summarize([4.0]).std is None
    c = summarize([0.0, 0.0, 1.0], floor=0.0)  # a count: the t interval would reach -1.10
    assert (c.lo, c.hi) == pytest.approx((0.0, 1.7676), abs=1e-4) and summarize([0.0, 0.0, 1.0]).lo < -1.0


def test_robustness_intervals_of_counts_and_distances_do_not_go_below_zero() -> None:
    from sim.report.robustness import _cell

    def result(contacts: int, rms: float) -> dict:
        robot = {"shelf_contacts": contacts, "robot_contacts": 0, "navigation": {"localisation_rms_m": rms}}
        return {"status": "success", "makespan_s": 90.0 + contacts, "robots": [robot]}

    cell = _cell("realism", "nominal", "mpso", [result(0, 0.01), result(0, 0.02), result(1, 0.4)])
    assert cell.contacts.lo == 0.0 and cell.localisation.lo == 0.0 and cell.contacts.hi > 1.0
    assert cell.makespan.lo > 0.0


def test_thesis_per_run_tables_reproduce_its_means_and_verdicts() -> None:
    ref = load_reference()
    for env in ("env1", "env2", "env3"):
        for pl in ("mpso", "epso"):
            runs, mean = ref["comparison"][env]["runs"][pl], ref["comparison"][env]["mean"][pl]
            for q in ("length", "time"):
                assert np.mean(runs[q], axis=0) == pytest.approx(mean[q], abs=0.011)
    # the standard deviations its text quotes for Figures 4.20, 4.35 and 4.50
    sd = {e: np.std(ref["comparison"][e]["runs"]["epso"]["time"], axis=0, ddof=1) for e in ("env1", "env2", "env3")}
    assert sd["env1"] == pytest.approx([3.49, 5.09, 7.0], abs=0.02)
    assert sd["env2"][0] == pytest.approx(15.12, abs=0.01)
    assert sd["env3"] == pytest.approx([6.56, 4.23, 4.09], abs=0.01)
    tests = {(t.env, t.robot, t.quantity): t for t in own_tests(ref)}
    assert len(tests) == 18
    for r in ("robot1", "robot2"):  # Table 4.9: epso slower on env2, so the thesis' claim cannot hold
        assert tests[("env2", r, "time")].thesis_says == "epso higher"
        assert tests[("env2", r, "time")].verdict != "holds"
    assert tests[("env1", "robot1", "length")].verdict == "holds"
    verdicts = [t.verdict for t in tests.values()]  # docs/report.md quotes these counts
    assert (verdicts.count("holds"), verdicts.count("inconclusive")) == (9, 9)


def test_store_without_plan_or_trajectory_fields(tmp_path: Path, real_rows: list) -> None:
    old = []
    for s, st, r in real_rows:
        if r is not None:
            r = json.loads(json.dumps(r))
            for rob in r["robots"]:
                for k in ("plan", "trajectory", "status"):
                    rob.pop(k, None)
        old.append((s, st, r))
    paths_only = json.loads(json.dumps(real_rows[0][2]))
    for rob in paths_only["robots"]:  # a trial of explicit paths stores only path and waypoints
        rob["plan"] = {k: rob["plan"][k] for k in ("path", "waypoints")}
    old.append(({**real_rows[0][0], "seed": 99}, real_rows[0][1], paths_only))
    d = build_report(write_store(tmp_path / "old", old))
    flagged = [o for o in d.observations if o.cell.layer == "planned"]
    assert flagged and all(o.ok and o.flag == "plan validity not stored" for o in flagged)
    from sim.report.markdown import render

    assert "No planned-vs-driven overlay" in render(d)
    # written while the workers draw, the text first assumes every figure: it must drop the overlay not drawn
    text = write_report(tmp_path / "old", workers=2).read_text(encoding="utf-8")
    assert "No planned-vs-driven overlay" in text and "figures/overlay-" not in text
    assert "figures/errorbars-planned-length.png" in text
    assert not list((tmp_path / "old" / "figures").glob("overlay-*"))


def test_bad_input_fails_before_anything_is_written(tmp_path: Path, real_rows: list) -> None:
    d = write_store(tmp_path / "s", real_rows[:2])
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump([{"id": "x", "candidate": "epso", "baseline": "mpso", "metric": "speed",
                                    "better": "lower"}]))
    with pytest.raises(InputError, match=re.escape("bad.yaml: [0].metric:")):
        write_report(d, claims=bad)
    assert not (d / "report.md").exists() and not (d / "figures").exists()
    with pytest.raises(InputError, match="results.sqlite: missing"):
        write_report(tmp_path)
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "results.sqlite").write_text("not a database")
    with pytest.raises(InputError, match="results store is damaged"):
        write_report(tmp_path / "junk")
    assert len(load_claims(CLAIMS_DIR / "thesis.yaml")) >= 6
    assert all(load_claims(f) for f in CLAIMS_DIR.glob("*.yaml"))  # every shipped claim file loads


def test_cli_report_writes_and_refuses_bad_input(tmp_path: Path, real_rows: list,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from sim.cli import main

    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "results.sqlite: missing" in err[0]
    d = write_store(tmp_path / "s", real_rows)
    assert main(["report", str(d), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert f"wrote {d / 'report.md'}" in out and "| claim | layer |" in out
    md = (d / "report.md").read_text()
    assert f"Produced by `epso-sim report {d} --no-figures`" in md and not (d / "figures").exists()


def test_parameter_study_is_found_matched_to_table_4_1_and_drawn(tmp_path: Path, real_rows: list) -> None:
    from sim.report.figures import parameter_figure
    from sim.report.studies import find_studies

    rows = []
    for i, swarm in enumerate((150, 20, 80, 50, 100)):  # stored out of order on purpose
        for s, _, r in real_rows:
            if s["planner"] == "mpso" and r is not None:
                res = relabel(r, "epso", 1.0 + 0.01 * i + 0.001 * s["seed"])
                rows.append(({**s, "planner": "epso", "block": "swarm", "params": {"planner.swarm_size": swarm}},
                             res["status"], res))
    d = build_report(write_store(tmp_path / "st", rows))
    (study,) = find_studies(d.observations, load_reference())
    assert study.varied == ("planner.swarm_size",) and study.thesis_table == "Table 4.1"
    assert study.labels() == [f"swarm_size={v}" for v in (20, 50, 80, 100, 150)]
    assert study.thesis["planned_length_m"]["robot1"] == (104.97, 104.39, 104.78, 104.75, 104.26)
    lengths = [s.mean for s in study.summaries["planned_length_m"]["robot1"]]
    base = np.mean(_from_sqlite(write_store(tmp_path / "ref", real_rows[:3]), "mpso", "planned_length_m", 0, False))
    assert lengths[0] == pytest.approx(base * 1.011, rel=1e-3)  # swarm 20 was stored second (i = 1)
    png = parameter_figure("t", study.labels(), list(study.summaries.items()), study.thesis, tmp_path / "s.png")
    with Image.open(png) as im:  # closed: the suite runs with warnings (ResourceWarning) as errors
        assert im.size == SIZE_PX


def test_generated_floors_are_replicates_of_one_cell(real_rows: list) -> None:
    from sim.report.observations import collect
    from sim.sweep.store import StoredTrial

    family = {"scenario": None, "family": "warehouse", "family_params": {"robots": 3}, "seed": 0}
    trials = [StoredTrial(f"k{i}", "t", {**s, **family, "floor_seed": i}, st, r, None, 0.0, 1.0, "h", "w", None, None)
              for i, (s, st, r) in enumerate(real_rows) if s["planner"] == "mpso"]
    outcomes, obs = collect(trials)
    cells = {o.cell for o in outcomes}
    assert {(c.layer, c.scenario) for c in cells} == {("kinematic", "warehouse(robots=3)"),
                                                      ("planned", "warehouse(robots=3)")}
    assert sorted({o.unit for o in obs}) == [(0, 0), (1, 0), (2, 0)]


def test_a_seed_counts_its_plan_once_preferring_a_checkable_record(real_rows: list) -> None:
    from sim.report.observations import UNCHECKED, collect
    from sim.sweep.store import StoredTrial

    s, st, r = next(row for row in real_rows if row[0]["planner"] == "epso")
    bare = json.loads(json.dumps(r))
    for rob in bare["robots"]:
        rob.pop("plan")
    trials = [StoredTrial(k, "t", {**s, "dynamics": dyn}, stat, res, None, 0.0, 1.0, "h", "w", None, None)
              for k, dyn, stat, res in (("a", "mujoco", "error", None), ("b", "kinematic", st, bare),
                                        ("c", "plan", st, r))]
    outcomes, obs = collect(trials)
    planned = [o for o in obs if o.cell.layer == "planned"]
    assert len(planned) == len(r["robots"]) and all(o.flag != UNCHECKED for o in planned)
    assert [o.ok for o in planned] == [rob["plan"]["reached_goal"] and rob["plan"]["collision_free"]
                                       for rob in r["robots"]]
    assert sum(o.cell.layer == "planned" for o in outcomes) == 1
