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


def _realism(result: dict[str, Any]) -> dict[str, Any] | None:
    return (result.get("parameters") or {}).get("realism")


def robustness_cells(trials: Sequence[Any]) -> list[Cell]:
    """The table's cells from stored trials (empty without realism trials)."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for t in trials:
        r = t.result
        real = None if r is None else _realism(r)
        if real is None:
            continue
        n_actors = len(real.get("actors") or [])
        if n_actors == 0:
            groups[("realism", str(real.get("preset")), r["planner"])].append(r)
        if real.get("preset") == "nominal":
            groups[("actors", str(n_actors), r["planner"])].append(r)
    return [_cell(axis, level, planner, rs) for (axis, level, planner), rs in sorted(groups.items(), key=_order)]


def _order(item: tuple) -> tuple:
    (axis, level, planner), _ = item
    rank = LEVELS.index(level) if axis == "realism" and level in LEVELS else (int(level) if level.isdigit() else 99)
    return (axis != "realism", rank, planner)


def _cell(axis: str, level: str, planner: str, results: list[dict[str, Any]]) -> Cell:
    ok = [r for r in results if r["status"] == "success"]
    contacts = [sum(int(x.get("shelf_contacts", 0)) + int(x.get("robot_contacts", 0))
                    + int((x.get("navigation") or {}).get("actor_contacts", 0)) for x in r["robots"]) for r in results]
    loc = [sum(float(x["navigation"]["localisation_rms_m"]) for x in r["robots"]) / len(r["robots"])
           for r in results if all(x.get("navigation") for x in r["robots"])]
    return Cell(axis, level, planner, wilson(len(ok), len(results)), summarize(contacts),
                summarize([float(r["makespan_s"]) for r in ok if r.get("makespan_s") is not None]), summarize(loc))


def ranking(cells: Sequence[Cell], level: str) -> list[str]:
    """Planners at a realism level, best first: success rate, then makespan."""
    at = [c for c in cells if c.axis == "realism" and c.level == level]
    return [c.planner for c in sorted(at, key=lambda c: (-c.success.p, _finite(c.makespan.mean), c.planner))]


def _finite(x: float) -> float:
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


def verdict(cells: Sequence[Cell]) -> Verdict:
    """Supported when the nominal ranking keeps the none ranking (τ ≥ TAU_SUPPORTED, same best
    planner); not supported when τ < 0 or the best planner changes with τ < TAU_SUPPORTED."""
    rankings = {lv: ranking(cells, lv) for lv in LEVELS if ranking(cells, lv)}
    base = rankings.get("none", [])
    taus = {lv: kendall(base, r) for lv, r in rankings.items() if lv != "none"}
    tau, nominal = taus.get("nominal"), rankings.get("nominal", [])
    if tau is None:
        word = "inconclusive"
    elif tau >= TAU_SUPPORTED and nominal[:1] == base[:1]:
        word = "supported"
    elif tau < 0 or nominal[:1] != base[:1]:
        word = "not supported"
    else:
        word = "inconclusive"
    return Verdict(word, taus, rankings)


def _ci(s: Summary, digits: int = 2) -> str:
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
           "Success: Wilson 95 %; other columns mean [t 95 %]; makespan over successful trials; localisation: "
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
        out.append(f"- {lv}: {' > '.join(r)}{tau}")
    out += ["", f"Supported when the nominal ranking keeps the none ranking (τ ≥ {TAU_SUPPORTED}, same best planner).",
            ""]
    if figure is not None:
        out += [f"![robustness]({figure.as_posix()})", ""]
    return out


def robustness_figure(cells: Sequence[Cell], path: Path) -> Path | None:
    """Success rate and localisation error against realism level, success against actor density."""
    if not cells:
        return None
    from sim.report.figures import _panels, planner_color, save

    fig, axes = _panels(3, "Robustness: outcomes against realism level and actor density (95% intervals)")
    panels = [("realism", "success", axes[0], "success rate"), ("realism", "loc", axes[1], "localisation RMS (m)"),
              ("actors", "success", axes[2], "success rate")]
    for axis, what, ax, label in panels:
        levels = list(dict.fromkeys(c.level for c in cells if c.axis == axis))
        for planner in dict.fromkeys(c.planner for c in cells):
            xs, ys, lo, hi = [], [], [], []
            for c in cells:
                if c.axis != axis or c.planner != planner:
                    continue
                y, a, b = ((c.success.p, c.success.lo, c.success.hi) if what == "success" else
                           (c.localisation.mean, c.localisation.lo, c.localisation.hi))
                if not math.isfinite(y):
                    continue
                xs.append(levels.index(c.level))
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
