"""report.md from the computed report: sections in the order a reviewer reads them.

Outcome rates first, then metric summaries, claim verdicts per layer, the thesis side by
side, parameter studies, figures and the methods. Text only: every number comes from
``sim.report.tables`` applied to values computed from the store.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import sim.report.robustness as robustness
import sim.report.tables as tables
from epso.paths import ROOT
from sim.report.data import ReportData
from sim.report.metrics import LAYERS
from sim.report.thesis import EXECUTION_TIME

METHODS = """\
- **Rates**: success = every robot of the trial succeeded (trial status `success`; in the planned
  layer: every robot's plan is collision-free and reaches the goal). Reach = a robot arrived clean
  (`reached_clean`: at its goal without a shelf or robot contact; those that touched are counted
  apart) or, in the planned layer, its plan counts. Intervals are Wilson score 95% intervals.
- **Metrics**: mean, sample std (ddof = 1) and the t-based 95% interval of the mean, with n.
  Driven length, travel time, driven turn points and energy count only robots that arrived clean;
  planned metrics count only plans that are collision-free and reach the goal. The rest are counted
  in the outcome table's "not counted" column. A spread of exactly zero over two or more seeds is
  flagged: there the seeds are not replicates; use generated scenario families for real replicates.
- **Claims**: the improvement Δ (baseline − candidate for `lower` claims) from a paired t-test on
  the replicates both planners share, else Welch's; tested against the claim's declared margin δ:
  superiority H0: Δ ≤ δ, equivalence (TOST) within ±δ, inferiority H0: Δ ≥ −δ. One analysis (a
  reading of the thesis' unstated term × a design × block) is one family: Holm across all its claims,
  layers and groups, for each kind of test. Trend claims test an OLS effect over a swept parameter;
  safety claims a pooled contact rate.
- **Verdicts**, first rule that applies: *undefined* when the candidate reaches the goal less often;
  *by construction* where the claim declares geometry decides under this design; *inconclusive*
  without a test; *holds* when superiority by the margin is shown after Holm (the one-sided bound
  clears δ, not 0); *trivial* when equivalence is shown; *does not hold* when inferiority beyond δ
  is shown; else *inconclusive*. Per claim, the overall verdict is the intersection-union test over
  every cell of a block (docs/report.md "Verdicts").
"""


def table(t: tables.Table) -> str:
    """A GitHub markdown table."""
    header, rows = t
    if not rows:
        return "_(no rows)_\n"
    esc = [[c.replace("|", "\\|") for c in r] for r in [header, *rows]]
    lines = ["| " + " | ".join(esc[0]) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in esc[1:]]
    return "\n".join(lines) + "\n"


def shown_path(p: Path) -> str:
    """A path relative to the project root when it is inside it (the claim files), else as is."""
    try:
        return p.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return str(p)


def _header(d: ReportData) -> list[str]:
    """Title, provenance (which commands produced the store and this report) and counts."""
    meta = d.store.meta
    sweep_cmd = next((meta[k] for k in ("command", "command_line", "argv") if k in meta), None)
    errors = sum(t.status == "error" for t in d.store.trials)
    commits = sorted({t.git_commit or "–" for t in d.store.trials})
    versions = sorted({t.version or "–" for t in d.store.trials})
    out = [f"# Report: {meta.get('sweep') or d.store.trials[0].sweep or d.store.path.parent.name}", "",
           f"Produced by `{d.command}` from `{d.store.path}` ({len(d.store.trials)} trials, {errors} errors).",
           f"The store was written by `{sweep_cmd}`." if sweep_cmd else
           "The store's meta table does not record the command that wrote it.",
           f"Claims: `{shown_path(d.claims_path)}`. Project versions: {', '.join(versions)}; "
           f"commits: {', '.join(commits)}.",
           *_versions_lines(d),
           "Every number below is computed from the store by that command.", ""]
    if meta.get("created_at"):
        out.insert(4, f"Sweep created at {_utc(meta['created_at'])}.")
    return out


def _versions_lines(d: ReportData) -> list[str]:
    """The dependency versions the trials ran on; a warning when the store mixes sets."""
    from epso.versions import describe

    sets = sorted({describe(t.versions) if t.versions else "not recorded" for t in d.store.trials})
    if len(sets) == 1:
        return [f"Dependencies: {sets[0]}."]
    counts = {s: sum((describe(t.versions) if t.versions else "not recorded") == s for t in d.store.trials)
              for s in sets}
    listed = "; ".join(f"{s} ({n} trials)" for s, n in counts.items())
    return [f"**Warning: the store mixes dependency versions** (numbers may differ by ulps between them): {listed}."]


def _utc(stamp: str) -> str:
    """The store's created_at (Unix seconds, as the runner writes it) as a UTC date a reader can use."""
    try:
        return datetime.fromtimestamp(float(stamp), tz=UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    except (TypeError, ValueError, OverflowError, OSError):
        return str(stamp)


def _metrics(d: ReportData) -> list[str]:
    """One metric table per cell, with its zero-spread warnings."""
    out = ["## Metrics per cell and robot", "", "mean ± std [95% CI] (n)", ""]
    for cell, t, warnings in tables.metric_tables(d.observations):
        out += [f"### {cell.layer} · {cell.scenario} · {cell.planner} · {cell.avoidance} · "
                f"{cell.params_label()} · {cell.block or '–'}", "", table(t)]
        if warnings:
            out += [f"> **Warning: zero spread across seeds** ({'; '.join(warnings)}): the seeds are not "
                    "replicates here. Use generated scenario families for real replicates.", ""]
    return out


def _claims(d: ReportData) -> list[str]:
    """Verdict counts, then one verdict table per layer."""
    n = f"{len(d.claims)} claims, {len(d.claim_tests)} tests"
    out = ["## Claims", "", f"Claim file `{shown_path(d.claims_path)}` ({n}).", ""]
    if not d.claim_tests:
        return out + ["No claim could be tested: the store has no cells in which both planners of a claim ran.", ""]
    out += [table(tables.verdict_counts(d.claim_tests)), ""]
    out += ["### Overall verdict per claim (intersection-union over every layer, map and robot)", "",
            "A claim stated for every robot on every map holds overall only if it holds in every cell; each "
            "column is one analysis (a reading of the thesis' unstated fitness term and a design: `shared` "
            "epso smooths mpso's waypoints of the same seed, `independent` each planner runs its own swarm). "
            "The last column says whether the conclusion survives the choice of reading and design.", "",
            table(tables.overall_table(d.claim_tests)), ""]
    for layer in LAYERS:
        t = tables.verdict_table(d.claim_tests, layer)
        if t[1]:
            out += [f"### Verdicts: {layer} results", "", table(t), ""]
    return out


def _thesis(d: ReportData) -> list[str]:
    """Our means beside the thesis', and the tests on the thesis' own runs."""
    out = ["## Against the thesis", "",
           f"The thesis' time column is its {EXECUTION_TIME}. Its closest analogue here is "
           "computation + travel (the plan's `planning_time_s` plus the robot's simulated `time_to_goal_s`), "
           "set beside it first; travel time and planning time follow apart. None of them is the thesis' "
           "quantity (its MATLAB wall time also paid the animation), so the ratios are labelled, and travel "
           "time is never called execution time.", ""]
    if d.side:
        out += ["### Our means beside Tables 4.6, 4.9 and 4.12", "", table(tables.side_table(d.side)), ""]
    else:
        out += ["No default-parameter mpso/epso trials on thesis-env1..3 in the store.", ""]
    out += ["### The same tests on the thesis' own per-run tables (4.7-4.8, 4.10-4.11, 4.13-4.14)", "",
            "Claim: epso < mpso, per map, robot and quantity; Welch (the runs are separate simulations), "
            "Holm across these 18 tests, 1% margin.", "", table(tables.own_table(d.own)), ""]
    env2 = [t for t in d.own if t.env == "env2" and t.quantity == "time" and t.robot in ("robot1", "robot2")]
    if env2:
        out += ["Table 4.9 already contradicts the thesis' conclusion (\"EPSO ... shorter execution time ... for "
                "every robot in all three warehouse environments\") for env2's robots 1-2: "
                + "; ".join(f"{t.robot}: epso {tables.num(t.comparison.mean_candidate)} s vs mpso "
                            f"{tables.num(t.comparison.mean_baseline)} s, verdict {t.verdict}" for t in env2) + ".", ""]
    return out


def _studies(d: ReportData) -> list[str]:
    """One table (and figure) per parameter study."""
    out = ["## Parameter studies", ""]
    if not d.studies:
        return out + ["No parameter study in the store (no planned cells differing only in planner parameters).", ""]
    for i, s in enumerate(d.studies):
        out += [f"### {s.scenario} · {s.planner} · {', '.join(s.varied)} · {s.block or '–'}"
                + (f" (thesis {s.thesis_table})" if s.thesis_table else ""), "", table(tables.study_table(s))]
        fig = d.figures.get(f"study-{i}")
        if fig:
            out += [f"![parameter study]({fig.as_posix()})", ""]
    return out


CAPTIONS = {
    "errorbars-planned-length": "Planned length, mean ± 1 std over seeds, per map, robot and planner "
                                "(valid plans only; as the thesis' Figure 4.19).",
    "errorbars-planned-turns": "Planned turn points (thesis counting), mean ± 1 std.",
    "errorbars-driven-length": "Driven length of robots that arrived, mean ± 1 std.",
    "errorbars-travel-time": "Travel time (simulated) of robots that arrived, mean ± 1 std "
                             "(the motion part of the thesis' 'execution time', Figure 4.20).",
    "success-rates": "Success rate per scenario, planner and layer, Wilson 95% interval.",
    "convergence": "Total best fitness (robots summed) per PSO step, mean over seeds, left axis; the sampling "
                   "planners' path cost on their own right axis (not a fitness); thesis start/end as markers.",
    "overlay": "Planned (dashed) vs driven (solid) paths, lowest seed per planner, MuJoCo where stored.",
}


def caption(key: str) -> str:
    """What a figure shows, from the longest caption key its name starts with."""
    best = max((k for k in CAPTIONS if key.startswith(k)), key=len, default=None)
    return CAPTIONS[best] if best else ""


def _figures(d: ReportData) -> list[str]:
    """The figures not shown elsewhere, each with what it shows."""
    out = ["## Figures", ""]
    for key, path in d.figures.items():
        if not key.startswith(("study-", "robustness")):
            out += [f"**{key}**: {caption(key)}", "", f"![{key}]({path.as_posix()})", ""]
    if not any(k.startswith("overlay") for k in d.figures):
        out += ["No planned-vs-driven overlay: the store's results hold no plan paths or trajectories "
                "(trial results from before per-robot `plan`/`trajectory` fields).", ""]
    return out


def render(d: ReportData) -> str:
    """The whole report.md."""
    parts: list[str] = _header(d)
    parts += ["## Outcome rates", "", table(tables.outcome_table(d.outcomes, d.observations)), ""]
    parts += _claims(d) + _thesis(d) + _metrics(d) + _studies(d)
    parts += robustness.section_lines(robustness.robustness_cells(d.store.trials), d.figures.get("robustness"))
    parts += _figures(d)
    parts += ["## Methods", "", METHODS]
    return "\n".join(parts)
