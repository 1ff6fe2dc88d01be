"""``write_report(store_dir)``: compute everything from the store, draw, write report.md.

The claim file is validated and the store read before anything is written; the claims are
tested (and report.md's text made) while the figure workers draw, since the figures need only
the observations. Figures and report.md go to a temporary folder inside DIR first and are moved
into place at the end, so a failure leaves the previous report intact and no half-written one.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path

from epso.paths import CLAIMS_DIR
from sim.report.claims import load_claims
from sim.report.data import ReportData
from sim.report.evaluate import evaluate
from sim.report.load import StoredTrial, load_store
from sim.report.markdown import render
from sim.report.metrics import plan_record
from sim.report.observations import cell_of, collect
from sim.report.pool import FigureJob, draw_all
from sim.report.studies import find_studies
from sim.report.thesis import ENVS, load_reference, own_tests, side_by_side

REPORT_FILE = "report.md"
FIGURES_DIR = "figures"
DEFAULT_CLAIMS = CLAIMS_DIR / "thesis.yaml"


def build_report(store_dir: str | Path, *, claims: str | Path | None = None, command: str | None = None) -> ReportData:
    """All of the report's numbers (no figures, nothing written)."""
    return _tested(_measured(store_dir, claims=claims, command=command))


def _measured(store_dir: str | Path, *, claims: str | Path | None, command: str | None) -> ReportData:
    """The report's numbers but the claims' tests (what the figures draw from): the claim file validated,
    the store read, observations, outcomes, the thesis side by side and the parameter studies."""
    claims_path = Path(claims) if claims is not None else DEFAULT_CLAIMS
    claim_list = load_claims(claims_path)
    store = load_store(store_dir)
    outcomes, observations = collect(store.trials)
    ref = load_reference()
    return ReportData(
        store=store, outcomes=tuple(outcomes), observations=tuple(observations), claims_path=claims_path,
        claims=claim_list, claim_tests=(), side=tuple(side_by_side(observations, ref)), own=tuple(own_tests(ref)),
        studies=tuple(find_studies(observations, ref)), command=command or f"epso-sim report {store_dir}",
    )


def _tested(d: ReportData) -> ReportData:
    """``d`` with its claims tested against its observations."""
    return replace(d, claim_tests=tuple(evaluate(d.claims, list(d.observations))))


def _tested_text(d: ReportData, figures: dict[str, Path]) -> tuple[ReportData, str]:
    """The claims tested and report.md's text with ``figures`` (key -> path relative to the report)."""
    done = _tested(d)
    return done, render(replace(done, figures=figures))


def convergence_curves(trials: Sequence[StoredTrial]) -> dict[tuple[str, str], list[list[float]]]:
    """Per (scenario, planner), default parameters: each plan's total best fitness per PSO step
    (robots summed; a robot that finished early keeps its last value). One curve per plan."""
    seen: set[tuple] = set()
    curves: dict[tuple[str, str], list[list[float]]] = defaultdict(list)
    for t in trials:
        if t.result is None:
            continue
        cell = cell_of(t.spec, "planned")
        key = (cell, t.spec.get("floor_seed"), t.spec.get("seed"))
        per_robot = [list(plan_record(r).get("convergence") or []) for r in t.result.get("robots", [])]
        if cell.params or key in seen or not any(per_robot):
            continue
        seen.add(key)
        n = max(len(c) for c in per_robot)
        total = [sum(c[min(i, len(c) - 1)] for c in per_robot if c) for i in range(n)]
        curves[(cell.scenario, cell.planner)].append(total)
    return dict(curves)


def _thesis_convergence() -> dict[str, dict[str, float]]:
    """The thesis' total best fitness at start and end per map, keyed by our scenario names."""
    ref = load_reference()
    out = {}
    for scen, env in ENVS.items():
        c = dict(ref["comparison"][env].get("convergence_total_gbest") or {})
        if c:
            out[scen] = {k: float(v) for k, v in c.items()}
    return out


def figure_jobs(d: ReportData, folder: Path) -> list[FigureJob]:
    """Every figure of the report as a job (key, drawing function, its arguments ending in the PNG path)."""
    import sim.report.figures as figs  # matplotlib: only when figures are drawn (not for --no-figures)
    from sim.report.overlay import overlay_figure, pick_trials
    from sim.report.robustness import robustness_cells, robustness_figure

    jobs = [FigureJob("errorbars-planned-length", figs.errorbar_figure,
                      (d.observations, "planned_length_m", "planned", folder / "errorbars-planned-length.png")),
            FigureJob("errorbars-planned-turns", figs.errorbar_figure,
                      (d.observations, "turn_points_planned", "planned", folder / "errorbars-planned-turns.png"))]
    for layer in ("kinematic", "physics"):
        for metric, slug in (("executed_length_m", "driven-length"), ("time_to_goal_s", "travel-time")):
            key = f"errorbars-{slug}-{layer}"
            jobs.append(FigureJob(key, figs.errorbar_figure, (d.observations, metric, layer, folder / f"{key}.png")))
    jobs.append(FigureJob("success-rates", figs.success_figure, (d.outcomes, folder / "success-rates.png")))
    jobs.append(FigureJob("convergence", figs.convergence_figure, (
        convergence_curves(d.store.trials), _thesis_convergence(), folder / "convergence.png"), weight=1.6))
    for scen, trials in pick_trials(d.store.trials).items():
        jobs.append(FigureJob(f"overlay-{scen}", overlay_figure, (scen, trials, folder / f"overlay-{_slug(scen)}.png"),
                              weight=2.0))
    for i, s in enumerate(d.studies):
        panels = [(m, s.summaries[m]) for m in s.summaries]
        title = f"{s.scenario} {s.planner}: {', '.join(s.varied)} (planned; mean and 95% CI)"
        jobs.append(FigureJob(f"study-{i}", figs.parameter_figure,
                              (title, s.labels(), panels, s.thesis, folder / f"study-{i}.png"), weight=1.4))
    jobs.append(FigureJob("robustness", robustness_figure,
                          (robustness_cells(d.store.trials), folder / "robustness.png")))
    return jobs


def draw_figures(d: ReportData, folder: Path, workers: int | None = None) -> dict[str, Path]:
    """Every figure of the report into ``folder`` (in ``workers`` processes, sim.report.pool);
    returns key -> path relative to the report."""
    folder.mkdir(parents=True, exist_ok=True)
    return _relative(draw_all(figure_jobs(d, folder), workers)[0])


def _relative(made: dict[str, Path | None]) -> dict[str, Path]:
    """The figures drawn, as paths relative to the report."""
    return {k: Path(FIGURES_DIR) / p.name for k, p in made.items() if p is not None}


def _drawn_and_text(d: ReportData, folder: Path, workers: int | None) -> str:
    """The figures drawn into ``folder`` while this process tests the claims and writes the text (assuming
    every figure is drawn; written again in the rare case one had nothing to draw)."""
    folder.mkdir(parents=True, exist_ok=True)
    jobs = figure_jobs(d, folder)
    expected = _relative({j.key: j.args[-1] for j in jobs})
    made, (done, text) = draw_all(jobs, workers, meanwhile=partial(_tested_text, d, expected))
    figures = _relative(made)
    return text if figures == expected else render(replace(done, figures=figures))


def _slug(text: str) -> str:
    """A file-name-safe version of a scenario label."""
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in text)


def write_report(store_dir: str | Path, *, claims: str | Path | None = None, figures: bool = True,  # noqa: PLR0913
                 command: str | None = None, out_dir: str | Path | None = None, workers: int | None = None) -> Path:
    """Write OUT_DIR/report.md and OUT_DIR/figures/*.png (OUT_DIR: STORE_DIR unless given, so a store
    on read-only media can be reported elsewhere; figures in ``workers`` processes); returns the report's path."""
    d = _measured(store_dir, claims=claims, command=command)
    out = Path(out_dir if out_dir is not None else store_dir)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".report-", dir=out))
    try:
        if figures:
            text = _drawn_and_text(d, tmp / FIGURES_DIR, workers)
        else:
            _, text = _tested_text(d, {})
        (tmp / REPORT_FILE).write_text(text, encoding="utf-8")
        if figures:
            shutil.rmtree(out / FIGURES_DIR, ignore_errors=True)
            os.replace(tmp / FIGURES_DIR, out / FIGURES_DIR)
        os.replace(tmp / REPORT_FILE, out / REPORT_FILE)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / REPORT_FILE
