"""The robustness section (issue 24): outcomes against realism level and actor density, and the
verdict on "the planner ranking survives realistic sensing".

Reads realism trials only (results whose parameters carry a ``realism`` block, sim.realism); a
store without them gets no section. Realism level: actor-free trials grouped by preset; actor
density: nominal trials grouped by their number of actors. Per cell: success rate (Wilson 95 %),
contacts per trial (shelf + robot + actor), makespan of successful trials and mean localisation
RMS (t 95 % intervals). Ranking: success rate, then makespan (lower better); the claim is
compared by Kendall's τ between the ``none`` ranking and each other level's.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.report.stats import Rate, Summary, summarize, wilson

LEVELS = ("none", "nominal", "double", "harsh")
CLAIM = "the planner ranking survives realistic sensing"
TAU_SUPPORTED = 0.6
"""Kendall's τ at or above which the none and nominal rankings count as the same ranking."""


@dataclass(frozen=True)
class Cell:
    """One (axis, level, planner) cell of the robustness table."""

    axis: str
    level: str
    planner: str
    success: Rate
    contacts: Summary
    makespan: Summary
    localisation: Summary


def _level(t: Any) -> tuple[str, int] | None:
    """(preset, number of actors) of a stored realism trial, None for any other trial. A sweep's
    ``realism.preset`` marks a trial (at ``none`` with truth and no actors the result itself has
    no realism block: it is today's trial); otherwise the result's realism block does."""
    r = t.result
    if r is None:
        return None
    real = (r.get("parameters") or {}).get("realism")
    preset = ((getattr(t, "spec", None) or {}).get("params") or {}).get("realism.preset")
    if real is None and preset is None:
        return None
    preset = preset if preset is not None else real.get("preset")
    return str(preset), len((real or {}).get("actors") or [])


def robustness_cells(trials: Sequence[Any]) -> list[Cell]:
    """The table's cells from stored trials (empty without realism trials)."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for t in trials:
        level = _level(t)
        if level is None:
            continue
        preset, n_actors = level
        r = t.result
        if n_actors == 0:
            groups[("realism", preset, r["planner"])].append(r)
        if preset == "nominal":
            groups[("actors", str(n_actors), r["planner"])].append(r)
    return [_cell(axis, level, planner, rs) for (axis, level, planner), rs in sorted(groups.items(), key=_order)]


def _order(item: tuple) -> tuple:
    """Sort key of a group: realism rows first, levels in preset or actor-count order, then planner."""
    (axis, level, planner), _ = item
    rank = LEVELS.index(level) if axis == "realism" and level in LEVELS else (int(level) if level.isdigit() else 99)
    return (axis != "realism", rank, planner)


def _cell(axis: str, level: str, planner: str, results: list[dict[str, Any]]) -> Cell:
    """One cell's rate and summaries from its trials' result dicts."""
    ok = [r for r in results if r["status"] == "success"]
    contacts = [sum(int(x.get("shelf_contacts", 0)) + int(x.get("robot_contacts", 0))
                    + int((x.get("navigation") or {}).get("actor_contacts", 0)) for x in r["robots"]) for r in results]
    loc = [sum(float(x["navigation"]["localisation_rms_m"]) for x in r["robots"]) / len(r["robots"])
           for r in results if all(x.get("navigation") for x in r["robots"])]
    times = [float(r["makespan_s"]) for r in ok if r.get("makespan_s") is not None]
    return Cell(axis, level, planner, wilson(len(ok), len(results)), summarize(contacts, floor=0.0),
                summarize(times, floor=0.0), summarize(loc, floor=0.0))  # none of the three can be negative


def ranking(cells: Sequence[Cell], level: str) -> list[str]:
    """Planners that succeeded at least once at a realism level, best first: success rate, then makespan
    (planners that never succeeded tie with each other: an order of them by name would carry no information)."""
    at = [c for c in cells if c.axis == "realism" and c.level == level and c.success.k]
    return [c.planner for c in sorted(at, key=lambda c: (-c.success.p, _finite(c.makespan.mean), c.planner))]


def separated(cells: Sequence[Cell], level: str) -> list[tuple[str, str]]:
    """Planner pairs (better, worse) at a level whose order lies beyond the 95 % intervals: success
    intervals apart, or equal success and makespan intervals apart."""
    at = {c.planner: c for c in cells if c.axis == "realism" and c.level == level}
    out = []
    for i, a in enumerate(order := ranking(cells, level)):
        for b in order[i + 1:]:
            ca, cb = at[a], at[b]
            if ca.success.lo > cb.success.hi:
                out.append((a, b))
            elif ca.success.k * cb.success.n == cb.success.k * ca.success.n and None not in (
                    ca.makespan.hi, cb.makespan.lo) and ca.makespan.hi < cb.makespan.lo:
                out.append((a, b))
    return out


def _finite(x: float) -> float:
    """``x``, or infinity for NaN (a cell without successful trials ranks last)."""
    return x if math.isfinite(x) else math.inf


def kendall(a: Sequence[str], b: Sequence[str]) -> float | None:
    """Kendall's τ of two rankings of the same planners (None with fewer than two in common)."""
    common = [p for p in a if p in b]
    if len(common) < 2:
        return None
    pa, pb = {p: i for i, p in enumerate(a)}, {p: i for i, p in enumerate(b)}
    pairs = [(x, y) for i, x in enumerate(common) for y in common[i + 1:]]
    agree = sum(1 if (pa[x] - pa[y]) * (pb[x] - pb[y]) > 0 else -1 for x, y in pairs)
    return agree / len(pairs)


@dataclass(frozen=True)
class Verdict:
    """The claim's verdict: supported / not supported / inconclusive, with τ per level."""

    verdict: str
    taus: dict[str, float | None]
    rankings: dict[str, list[str]]
    kept: tuple[int, int] = (0, 0)
    """Of the planner pairs ordered beyond the intervals at none: (kept in that order at nominal, all)."""


def verdict(cells: Sequence[Cell]) -> Verdict:
    """Supported when the nominal ranking keeps the none ranking (τ ≥ TAU_SUPPORTED, same best planner)
    and keeps at least one pair that none orders beyond the intervals; not supported when τ < 0 or
    the best planner changes; otherwise (or without successes to rank) inconclusive."""
    levels = [lv for lv in LEVELS if any(c.axis == "realism" and c.level == lv for c in cells)]
    rankings = {lv: ranking(cells, lv) for lv in levels}
    base = rankings.get("none", [])
    taus = {lv: kendall(base, r) for lv, r in rankings.items() if lv != "none"}
    tau, nominal = taus.get("nominal"), rankings.get("nominal", [])
    pairs = separated(cells, "none")
    pos = {p: i for i, p in enumerate(nominal)}
    kept = sum(1 for a, b in pairs if a in pos and b in pos and pos[a] < pos[b])
    if tau is None:
        word = "inconclusive"
    elif tau >= TAU_SUPPORTED and nominal[:1] == base[:1] and kept:
        word = "supported"
    elif tau < 0 or nominal[:1] != base[:1]:
        word = "not supported"
    else:
        word = "inconclusive"
    return Verdict(word, taus, rankings, (kept, len(pairs)))


def _ci(s: Summary, digits: int = 2) -> str:
    """A summary as 'mean [lo, hi]' (just the mean for one value, a dash for none)."""
    if s.n == 0:
        return "–"
    if s.lo is None:
        return f"{s.mean:.{digits}f}"
    return f"{s.mean:.{digits}f} [{s.lo:.{digits}f}, {s.hi:.{digits}f}]"


def section_lines(cells: Sequence[Cell], figure: Path | None) -> list[str]:
    """The report's "Robustness" section (no lines without realism trials)."""
    if not cells:
        return []
    out = ["## Robustness", "",
           "Realism level (actor-free trials, by preset) and actor density (nominal trials, by number of actors). "
           "Success: Wilson 95 %; other columns mean [t 95 %, clipped at 0: none can be negative]; makespan over "
           "successful trials; localisation: "
           "mean of the robots' RMS position error of the estimate.", "",
           "| axis | level | planner | success | contacts / trial | makespan (s) | localisation RMS (m) |",
           "|---|---|---|---|---|---|---|"]
    for c in cells:
        s = c.success
        rate = f"{s.k}/{s.n} ({s.p:.0%} [{s.lo:.0%}, {s.hi:.0%}])" if s.n else "–"
        out.append(f"| {c.axis} | {c.level} | {c.planner} | {rate} | {_ci(c.contacts)} | {_ci(c.makespan, 1)} | "
                   f"{_ci(c.localisation, 3)} |")
    v = verdict(cells)
    out += ["", f"**Claim: {CLAIM}.** Verdict: **{v.verdict}**. Ranking by success rate, then makespan:"]
    for lv, r in v.rankings.items():
        tau = "" if lv == "none" else f" (Kendall τ vs none: {'–' if v.taus.get(lv) is None else f'{v.taus[lv]:.2f}'})"
        out.append(f"- {lv}: {' > '.join(r) if r else 'no planner succeeded: nothing to rank'}{tau}")
    out.append("(planners that never succeeded at a level are left out of its ranking)")
    kept, total = v.kept
    out += ["", f"Of the {total} planner pairs that none orders beyond the 95 % intervals, nominal keeps {kept} in "
            f"that order. Supported when the nominal ranking keeps the none ranking (τ ≥ {TAU_SUPPORTED}, same best "
            "planner) and at least one such pair; with few seeds per cell most differences lie within the intervals.",
            ""]
    if figure is not None:
        out += [f"![robustness]({figure.as_posix()})", ""]
    return out


def robustness_figure(cells: Sequence[Cell], path: Path) -> Path | None:
    """Success rate and localisation error against realism level, success against actor density."""
    if not cells:
        return None
    from sim.report.figures import Margins, panel_figure, planner_color, save

    fig, axes = panel_figure(3, "Robustness: outcomes against realism level and actor density (95% intervals)",
                             margins=Margins(left=0.07, bottom=0.1, wspace=0.38))
    panels = [("realism", "success", axes[0], "success rate"), ("realism", "loc", axes[1], "localisation RMS (m)"),
              ("actors", "success", axes[2], "success rate")]
    for axis, what, ax, label in panels:
        levels = list(dict.fromkeys(c.level for c in cells if c.axis == axis))
        planners = list(dict.fromkeys(c.planner for c in cells))
        for k, planner in enumerate(planners):
            shift = 0.06 * (k - 0.5 * (len(planners) - 1))  # side by side, so equal values stay visible
            xs, ys, lo, hi = [], [], [], []
            for c in cells:
                if c.axis != axis or c.planner != planner:
                    continue
                y, a, b = ((c.success.p, c.success.lo, c.success.hi) if what == "success" else
                           (c.localisation.mean, c.localisation.lo, c.localisation.hi))
                if not math.isfinite(y):
                    continue
                xs.append(levels.index(c.level) + shift)
                ys.append(y)
                lo.append(y - (a if a is not None else y))
                hi.append((b if b is not None else y) - y)
            if xs:
                ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=planner, color=planner_color(planner))
        ax.set_xticks(range(len(levels)), levels)
        ax.set_xlabel("realism preset" if axis == "realism" else "actors in the scene (nominal)")
        ax.set_ylabel(label)
    axes[0].legend(loc="best")
    return save(fig, path)
