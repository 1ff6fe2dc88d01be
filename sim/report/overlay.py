"""Planned-vs-driven overlays per map, from the plans and final trajectories in the store.

One figure per scenario: a panel per planner (its lowest seed at default parameters,
MuJoCo's trial when there is one, else the kinematic twin's), each robot's planned path
dashed and its driven trajectory solid on the map, drawn by ``sim.viz.trial_figure.draw_trial``
(the same drawing as ``epso-sim trial --plot``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from epso.scenario.model import Scenario, load_scenario
from sim.report.figures import TITLE_Y, Margins, panel_figure, save
from sim.report.load import StoredTrial
from sim.report.observations import cell_of, layer_of, unit_of
from sim.viz.trial_figure import draw_trial

PREFERRED = {"physics": 0, "kinematic": 1}


def _scenario(spec: Mapping[str, Any]) -> Scenario | None:
    """The map of a spec: a built-in or file scenario, or its generated floor (regenerated from its seed)."""
    if spec.get("family"):
        from epso.generate import generate

        return generate(spec["family"], int(spec.get("floor_seed") or 0), **(spec.get("family_params") or {}))
    try:
        return load_scenario(spec["scenario"])
    except Exception:  # noqa: BLE001 - a map that no longer loads only loses its overlay
        return None


def pick_trials(trials: Sequence[StoredTrial]) -> dict[str, dict[str, StoredTrial]]:
    """Per scenario label and planner: the default-parameter trial to draw (physics, lowest seed)."""
    best: dict[str, dict[str, tuple[tuple, StoredTrial]]] = {}
    for t in trials:
        if t.result is None or layer_of(t.spec) not in PREFERRED:
            continue
        cell = cell_of(t.spec, layer_of(t.spec))
        if cell.params:
            continue
        rank = (PREFERRED[cell.layer], unit_of(t.spec))
        cur = best.setdefault(cell.scenario, {}).get(cell.planner)
        if cur is None or rank < cur[0]:
            best[cell.scenario][cell.planner] = (rank, t)
    return {s: {p: v[1] for p, v in sorted(d.items())} for s, d in sorted(best.items())}


ROW_MAX = 3
"""Up to this many planners the panels sit in one row; more get two rows (bigger maps)."""
MARGINS = Margins(left=0.05, right=0.82, bottom=0.07, top=0.9, wspace=0.3, hspace=0.3)
"""The maps' grid, with the figure's one legend to its right."""


def overlay_figure(scenario_label: str, trials: Mapping[str, StoredTrial], path: Path) -> Path | None:
    """One panel per planner of planned (dashed) vs driven (solid) paths and one legend for the figure
    (each entry once: the panels share robots' colours and markers); None if nothing to draw."""
    fig, axes = panel_figure(len(trials), f"{scenario_label}: planned (dashed) vs driven (solid)",
                             rows=1 if len(trials) <= ROW_MAX else 2, margins=MARGINS)
    drawn = 0
    legend: dict[str, object] = {}
    maps: dict[str, Scenario | None] = {}  # the panels share one map: parse its YAML once, not per planner
    for ax, (planner, t) in zip(axes, trials.items(), strict=True):
        where = json.dumps([t.spec.get(k) for k in ("scenario", "family", "floor_seed", "family_params")])
        if where not in maps:
            maps[where] = _scenario(t.spec)
        scen = maps[where]
        if scen is None:
            ax.set_axis_off()
            continue
        drawn += draw_trial(ax, scen, t.result or {})
        u = unit_of(t.spec)
        ax.set_title(f"{planner}, seed {u[1]}, {t.spec.get('dynamics')}: {t.status}", fontsize=9, y=TITLE_Y)
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    if legend:
        fig.legend(list(legend.values()), list(legend), loc="upper left", fontsize="small", frameon=False,
                   bbox_to_anchor=(MARGINS.right + 0.01, MARGINS.top))
    return save(fig, path) if drawn else None
