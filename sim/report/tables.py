"""The report's tables as rows of text: outcome rates, metric summaries, verdicts, the thesis.

Each function turns computed values into (header, rows) for ``markdown.table``; the
formatting of numbers lives here, once (``num``, ``interval``, ``rate``).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence

from sim.report.evaluate import ClaimTest
from sim.report.metrics import METRICS
from sim.report.observations import Cell, ReplicateOutcome, RobotObservation
from sim.report.stats import Rate, Summary, summarize, wilson
from sim.report.studies import Study
from sim.report.thesis import OwnTest, SideRow
from sim.report.verdicts import BY_CONSTRUCTION, VERDICTS, Comparison, overall

Table = tuple[list[str], list[list[str]]]


def num(x: float | None, digits: int = 2) -> str:
    """A number with ``digits`` decimals, or an en dash when there is none."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.{digits}f}"


def pval(p: float) -> str:
    """A p-value: three significant digits, ``<1e-4`` below that."""
    if math.isnan(p):
        return "–"
    return "<1e-4" if p < 1e-4 else f"{p:.3g}"


def interval(lo: float | None, hi: float | None, digits: int = 2) -> str:
    """``[lo, hi]`` or an en dash."""
    return "–" if lo is None or hi is None or math.isnan(lo) else f"[{num(lo, digits)}, {num(hi, digits)}]"


def rate(r: Rate) -> str:
    """``k/n = p [lo, hi]`` of a Wilson rate."""
    return "–" if r.n == 0 else f"{r.k}/{r.n} = {r.p:.2f} {interval(r.lo, r.hi)}"


def summary(s: Summary, digits: int = 2) -> str:
    """``mean ± std [lo, hi] (n)`` of a metric summary."""
    if s.n == 0:
        return "n=0"
    return f"{num(s.mean, digits)} ± {num(s.std, digits)} {interval(s.lo, s.hi, digits)} (n={s.n})"


def cell_columns(c: Cell) -> list[str]:
    """The columns that name a cell."""
    return [c.layer, c.scenario, c.planner, c.avoidance, c.params_label(), c.block or "–"]


CELL_HEADER = ["layer", "scenario", "planner", "avoidance", "parameters", "block"]


def outcome_table(outcomes: Sequence[ReplicateOutcome], observations: Sequence[RobotObservation]) -> Table:
    """Per cell: replicates, errors, success rate and each robot's reach rate (Wilson 95%), and the
    robots whose plan or drive did not count, with why."""
    by_cell: dict[Cell, list[ReplicateOutcome]] = defaultdict(list)
    for o in outcomes:
        by_cell[o.cell].append(o)
    flags: dict[Cell, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for ob in observations:
        if ob.flag:
            flags[ob.cell][f"{ob.robot}: {ob.flag}"] += 1
    rows = []
    for cell in sorted(by_cell):
        outs = by_cell[cell]
        ran = [o for o in outs if o.status != "error"]
        reach: dict[str, list[bool]] = defaultdict(list)
        for o in ran:
            for name, ok in o.robots:
                reach[name].append(ok)
        robots = "; ".join(f"{r} {rate(wilson(sum(v), len(v)))}" for r, v in sorted(reach.items()))
        flagged = "; ".join(f"{k} ×{n}" for k, n in sorted(flags[cell].items())) or "–"
        succ = wilson(sum(o.status == "success" for o in ran), len(ran))
        touched = sum(n for k, n in flags[cell].items() if "reached with contacts" in k)
        rows.append(cell_columns(cell) + [str(len(outs)), str(len(outs) - len(ran)), rate(succ), robots,
                                          str(touched), flagged])
    return CELL_HEADER + ["n", "errors", "success rate", "reached_clean rate per robot",
                          "reached, but with contacts", "not counted (why)"], rows


def metric_tables(observations: Sequence[RobotObservation]) -> list[tuple[Cell, Table, list[str]]]:
    """Per cell: a table of metric × robot summaries and the zero-spread warnings."""
    by_cell: dict[Cell, dict[str, list[RobotObservation]]] = defaultdict(lambda: defaultdict(list))
    for o in observations:
        by_cell[o.cell][o.robot].append(o)
    out = []
    for cell in sorted(by_cell):
        robots = sorted(by_cell[cell])
        rows, warnings = [], []
        for m in METRICS:
            if (m.source == "plan") != (cell.layer == "planned"):
                continue
            sums = [summarize([o.values[m.name] for o in by_cell[cell][r] if m.name in o.values]) for r in robots]
            if all(s.n == 0 for s in sums):
                continue
            rows.append([m.label + (f" [{m.unit}]" if m.unit else "")] + [summary(s, m.digits) for s in sums])
            if not m.is_count:
                warnings += [f"{r}: {m.label}" for r, s in zip(robots, sums, strict=True) if s.zero_spread]
        out.append((cell, (["metric"] + robots, rows), warnings))
    return out


def _test_label(c: Comparison) -> str:
    """The test used, with its pairs; an exact comparison says the seeds were not replicates."""
    if c.test == "exact":
        return "exact: no spread, seeds not replicates"
    return c.test + (f" ({c.n_pairs} pairs)" if c.test == "paired" else "")


def verdict_table(tests: Sequence[ClaimTest], layer: str) -> Table:
    """One row per tested group of the layer: reach rates, means, difference, tests, verdict."""
    header = ["claim", "scenario", "robot", "context", "reach cand.", "reach base.", "mean cand.", "mean base.",
              "improvement", "95% CI", "test", "p Welch", "p paired", "p Holm Δ>δ", "p Holm |Δ|<δ", "margin",
              "verdict", "note"]
    rows = []
    for t in tests:
        if t.layer != layer:
            continue
        c = t.comparison
        rows.append([t.claim.id, t.scenario, t.robot, t.context, rate(t.reach_candidate), rate(t.reach_baseline),
                     f"{num(c.mean_candidate)} (n={c.n_candidate})", f"{num(c.mean_baseline)} (n={c.n_baseline})",
                     num(c.delta), interval(*c.ci), _test_label(c),
                     pval(c.p_welch), pval(c.p_paired), pval(t.p_better_adj), pval(t.p_equivalent_adj), num(t.margin),
                     f"**{t.verdict}**", _note(t)])
    return header, rows


def _note(t: ClaimTest) -> str:
    """The test's note, or the by-construction reason where geometry decided."""
    if t.verdict == BY_CONSTRUCTION and t.claim.by_construction is not None:
        return t.claim.by_construction.reason
    return t.note or "–"


def overall_table(tests: Sequence[ClaimTest]) -> Table:
    """Per claim, the intersection-union verdict over all its cells (layers, maps, robots) in each analysis,
    and whether the conclusion is the same under every analysis (reading x design)."""
    by: dict[str, dict[str, list[ClaimTest]]] = defaultdict(lambda: defaultdict(list))
    for t in tests:  # one column per block: reproduce gives each reading x design its own block
        by[t.claim.id][f"{t.analysis.rsplit('/', 1)[-1]} ({t.design})"].append(t)
    analyses = sorted({a for v in by.values() for a in v})
    rows = []
    for cid, per in sorted(by.items()):
        got = {a: overall([t.verdict for t in ts], [t.p_superior_raw for t in ts]) for a, ts in per.items()}
        same = len({g.split(" (")[0] for g in got.values()}) == 1  # the verdict word, not the cell counts
        rows.append([cid, *[got.get(a, "–") for a in analyses], "yes" if same and len(got) > 1 else
                     ("–" if len(got) == 1 else "no")])
    return ["claim", *analyses, "same under every analysis"], rows


def verdict_counts(tests: Sequence[ClaimTest]) -> Table:
    """How many tests got each verdict, per claim and layer."""
    counts: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for t in tests:
        counts[(t.claim.id, t.layer)][t.verdict] += 1
    rows = [[cid, layer] + [str(v.get(x, 0)) for x in VERDICTS] for (cid, layer), v in sorted(counts.items())]
    return ["claim", "layer", *VERDICTS], rows


def side_table(rows: Sequence[SideRow]) -> Table:
    """Our means beside the thesis' (ratio, whether the thesis' mean is in our 95% CI)."""
    out = []
    for r in rows:
        inside = r.ours.contains(r.thesis_mean)
        out.append([r.env, r.planner, r.robot, r.quantity, r.ours_label, r.layer, num(r.thesis_mean),
                    summary(r.ours), num(r.ratio, 3), "–" if inside is None else ("yes" if inside else "no")])
    return ["map", "planner", "robot", "thesis quantity", "ours", "layer", "thesis mean", "ours mean ± std [CI] (n)",
            "ours / thesis", "thesis mean in our CI"], out


def own_table(tests: Sequence[OwnTest]) -> Table:
    """The report's tests on the thesis' own per-run tables."""
    rows = []
    for t in tests:
        c = t.comparison
        rows.append([t.env, t.robot, t.quantity, t.thesis_says, num(c.mean_candidate), num(c.mean_baseline),
                     num(c.delta), interval(*c.ci), pval(c.p_welch), pval(t.p_better_adj), num(t.margin),
                     f"**{t.verdict}**", t.note or "–"])
    return ["map", "robot", "quantity", "thesis' means say", "epso mean", "mpso mean", "improvement", "95% CI",
            "p Welch", "p Holm Δ>δ", "margin", "verdict", "effective n"], rows


def study_table(study: Study) -> Table:
    """A parameter study: per setting and robot, our planned metrics (and the thesis' where matched)."""
    rows = []
    for i, label in enumerate(study.labels()):
        for robot in sorted(study.summaries["planned_length_m"]):
            cells = [summary(study.summaries[m][robot][i]) for m in study.summaries]
            thesis = "; ".join(f"{m}={num(v[robot][i])}" for m, v in study.thesis.items() if robot in v)
            rows.append([label, robot, *cells, thesis or "–"])
    return ["setting", "robot", *study.summaries, f"thesis {study.thesis_table}".strip()], rows
