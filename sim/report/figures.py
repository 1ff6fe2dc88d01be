"""The report's summary figures (matplotlib's object API on the Agg canvas, no pyplot state).

Error bars per map, robot and planner (as the thesis' Figures 4.19-4.20: mean ± 1 std),
success-rate bars with Wilson intervals, convergence curves (the thesis' total global best
fitness per iteration) and parameter-study lines (Tables 4.1-4.3). Each function draws from
values the report computed, writes one PNG of SIZE_PX and returns its path.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from sim.report.metrics import BY_NAME
from sim.report.observations import ReplicateOutcome, RobotObservation
from sim.report.stats import summarize, wilson

FIGSIZE_IN = (12.0, 6.0)
DPI = 100
SIZE_PX = (int(FIGSIZE_IN[0] * DPI), int(FIGSIZE_IN[1] * DPI))
"""Every figure is this many pixels (width, height)."""
PNG_COMPRESSION = 3
"""zlib level of the PNGs: a third less encoding time than the default 6 for files 3-7% larger."""
TITLE_Y = 1.0
"""Panel titles just above the axes, given, not found: matplotlib's automatic title placement measures
every tick label to dodge top ticks, which the report's axes do not have (a tenth of the drawing time)."""


KNOWN_PLANNERS = ("mpso", "epso", "epso-safe", "rrt-star", "bit-star", "prm-star", "rrt-connect", "mpso-tuned")
"""Planners with a fixed colour, so a planner looks the same in every figure of a report."""


def planner_color(planner: str) -> str:
    """A planner's colour (tab10): fixed for the known planners, else stable from its name."""
    if planner in KNOWN_PLANNERS:
        return f"C{KNOWN_PLANNERS.index(planner)}"
    return f"C{(len(KNOWN_PLANNERS) + sum(planner.encode())) % 10}"


def save(fig: Figure, path: Path) -> Path:
    """Write the figure as a PNG of SIZE_PX."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, format="png", pil_kwargs={"compress_level": PNG_COMPRESSION})
    return path


@dataclass(frozen=True)
class Margins:
    """A figure's fixed subplot margins (figure fractions) and gaps (fractions of a panel)."""

    left: float = 0.06
    right: float = 0.99
    bottom: float = 0.08
    top: float = 0.89
    wspace: float = 0.22
    hspace: float = 0.3


def panel_figure(n: int, title: str, *, rows: int = 1, margins: Margins = Margins()) -> tuple[Figure, list]:
    """A figure of SIZE_PX with n axes (one row, or ``rows`` rows filled left to right) and a title.

    Fixed margins, not a layout engine: constrained layout measured every tick label, title and legend
    text in a drawing pass of its own before the real one (half the report's drawing time), and the
    report's figures have the same frame every time, so their margins are set once here."""
    cols = max(1, -(-max(n, 1) // rows))
    fig = Figure(figsize=FIGSIZE_IN, dpi=DPI)
    m = margins
    grid = fig.add_gridspec(rows, cols, left=m.left, right=m.right, bottom=m.bottom, top=m.top,
                            wspace=m.wspace, hspace=m.hspace)
    axes = [fig.add_subplot(grid[i // cols, i % cols]) for i in range(max(n, 1))]
    fig.suptitle(title, y=0.985, va="top")
    return fig, axes


def errorbar_figure(observations: Sequence[RobotObservation], metric: str, layer: str, path: Path) -> Path | None:
    """Mean ± 1 std of ``metric`` per map (panel), robot (x) and planner (offset), default parameters."""
    vals: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for o in observations:
        if o.cell.layer == layer and not o.cell.params and metric in o.values:
            vals[(o.cell.scenario, o.robot, o.cell.planner)].append(o.values[metric])
    if not vals:
        return None
    scenarios = sorted({k[0] for k in vals})
    planners = sorted({k[2] for k in vals})
    m = BY_NAME[metric]
    fig, axes = panel_figure(len(scenarios), f"{m.label} ({layer}): mean ± 1 std over seeds")
    width = 0.8 / len(planners)
    for ax, scen in zip(axes, scenarios, strict=False):
        robots = sorted({k[1] for k in vals if k[0] == scen})
        for j, pl in enumerate(planners):
            xs, ys, es = [], [], []
            for i, r in enumerate(robots):
                s = summarize(vals.get((scen, r, pl), []))
                if s.n:
                    xs.append(i - 0.4 + width * (j + 0.5))
                    ys.append(s.mean)
                    es.append(s.std or 0.0)
            ax.errorbar(xs, ys, yerr=es, fmt="o", capsize=4, color=planner_color(pl), label=pl)
        ax.set_xticks(range(len(robots)), robots)
        ax.set_title(scen, y=TITLE_Y)
        ax.set_ylabel(f"{m.label} [{m.unit}]" if m.unit else m.label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    return save(fig, path)


def success_figure(outcomes: Sequence[ReplicateOutcome], path: Path) -> Path | None:
    """Success rate with its Wilson 95% interval per scenario (group) and planner × layer (bar)."""
    groups: dict[tuple[str, str, str], list[bool]] = defaultdict(list)
    for o in outcomes:
        if not o.cell.params:
            groups[(o.cell.scenario, o.cell.planner, o.cell.layer)].append(o.status == "success")
    if not groups:
        return None
    scenarios = sorted({k[0] for k in groups})
    series = sorted({(k[1], k[2]) for k in groups})
    hatch = {"planned": "", "kinematic": "//", "physics": ".."}
    fig, axes = panel_figure(1, "success rate per scenario (default parameters), Wilson 95% interval")
    ax = axes[0]
    width = 0.8 / len(series)
    for j, (pl, layer) in enumerate(series):
        xs, ys, lo, hi = [], [], [], []
        for i, scen in enumerate(scenarios):
            flags = groups.get((scen, pl, layer))
            if flags:
                r = wilson(sum(flags), len(flags))
                xs.append(i - 0.4 + width * (j + 0.5))
                ys.append(r.p)
                lo.append(r.p - r.lo)
                hi.append(r.hi - r.p)
        ax.bar(xs, ys, width=width * 0.95, yerr=[lo, hi], capsize=3, color=planner_color(pl),
               hatch=hatch.get(layer, ""), edgecolor="black", label=f"{pl} {layer}")
    ax.set_xticks(range(len(scenarios)), scenarios)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.legend(fontsize="x-small", ncols=3)
    return save(fig, path)


def _is_swarm(planner: str) -> bool:
    """PSO planners record fitness per waypoint step; the sampling planners record path cost per iteration."""
    return "pso" in planner


def convergence_figure(curves: Mapping[tuple[str, str], Sequence[Sequence[float]]],
                       thesis: Mapping[str, Mapping[str, float]], path: Path) -> Path | None:
    """Mean total best fitness (summed over robots) per PSO step, per scenario panel and planner, on the left
    axis; the sampling planners' path cost per recorded iteration on a separate right axis (a cost in metres
    is not a PSO fitness); the thesis' start and end totals (Figures 4.12, 4.18, ...) as markers where known."""
    if not curves:
        return None
    scenarios = sorted({k[0] for k in curves})
    planners = sorted({k[1] for k in curves})
    fig, axes = panel_figure(len(scenarios), "convergence, mean over seeds: PSO fitness (left), sampling cost (right)",
                             margins=Margins(right=0.95, wspace=0.62))
    for ax, scen in zip(axes, scenarios, strict=False):
        cost_ax = None
        for pl in planners:
            runs = curves.get((scen, pl))
            if not runs:
                continue
            if not _is_swarm(pl) and cost_ax is None:
                cost_ax = ax.twinx()
                cost_ax.set_ylabel("sampling planners: total path cost (m)")
            target = ax if _is_swarm(pl) else cost_ax
            n = max(len(c) for c in runs)
            padded = np.array([list(c) + [c[-1]] * (n - len(c)) for c in runs if len(c)])
            target.plot(np.arange(1, n + 1), padded.mean(axis=0), color=planner_color(pl),
                        ls=("-", "--", ":", "-.")[planners.index(pl) % 4],
                        label=f"{pl} (n={len(padded)})" + ("" if _is_swarm(pl) else ", right axis"))
        ref = thesis.get(scen)
        if ref:
            ax.plot([1], [ref["start"]], "k^", label="thesis start")
            for key, mark in (("mpso", "kx"), ("epso", "k+")):
                if f"{key}_end" in ref:
                    ax.plot([ref[f"{key}_iteration"]], [ref[f"{key}_end"]], mark, markersize=10,
                            label=f"thesis {key} end")
        ax.set_title(scen, y=TITLE_Y)
        ax.set_xlabel("PSO step (waypoint) / sampling checkpoint")
        ax.set_ylabel("PSO: total best fitness")
        ax.grid(alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        if cost_ax is not None:
            more = cost_ax.get_legend_handles_labels()
            handles, labels = handles + more[0], labels + more[1]
        ax.legend(handles, labels, fontsize="x-small")
    return save(fig, path)


def parameter_figure(title: str, xlabels: Sequence[str], panels: Sequence[tuple[str, Mapping[str, list]]],
                     thesis: Mapping[str, Mapping[str, Sequence[float]]], path: Path) -> Path:
    """Parameter-study lines: one panel per metric, one line per robot (mean with its 95% CI)
    over the settings ``xlabels``; the thesis' values for the same settings dashed."""
    fig, axes = panel_figure(len(panels), title, margins=Margins(left=0.07, right=0.95, bottom=0.12, wspace=0.3))
    x = np.arange(len(xlabels))
    for ax, (metric, per_robot) in zip(axes, panels, strict=False):
        m = BY_NAME[metric]
        for i, (robot, summaries) in enumerate(sorted(per_robot.items())):
            ys = np.array([s.mean if s.n else np.nan for s in summaries])
            lo = np.array([s.mean - s.lo if s.lo is not None else 0.0 for s in summaries])
            hi = np.array([s.hi - s.mean if s.hi is not None else 0.0 for s in summaries])
            ns = sorted({s.n for s in summaries})
            n = f"n={ns[0]}" if len(ns) == 1 else f"n={ns[0]}-{ns[-1]}"
            ax.errorbar(x, ys, yerr=[lo, hi], marker="o", capsize=3, color=f"C{i}", label=f"{robot} (ours, {n})")
            ref = thesis.get(metric, {}).get(robot)
            if ref is not None:
                ax.plot(x, ref, "--", marker="s", color=f"C{i}", alpha=0.6, label=f"{robot} (thesis)")
        ax.set_xticks(x, xlabels, fontsize="small", rotation=20)
        ax.set_ylabel(f"{m.label} [{m.unit}]" if m.unit else m.label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="x-small")
    return save(fig, path)
