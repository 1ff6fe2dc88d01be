"""Parameter studies found in the store: planned cells that differ only in planner parameters.

A study is every planned-layer cell of one scenario, planner, block and context whose
parameters differ. Studies of ``swarm_size``, ``bezier_points`` and the constant
coefficients (``w_start``/``c1_start``/``c2_start``) are matched to the thesis' Tables 4.1,
4.2 and 4.3 setting by setting, so the figure can draw the thesis' values beside ours.
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sim.report.observations import Cell, RobotObservation
from sim.report.stats import Summary, summarize

STUDY_METRICS = ("planned_length_m", "turn_points_planned", "planning_time_s")
THESIS_TIME = "execution time (MATLAB wall: computation + motion, not our planning time)"
"""The key of the thesis' time column in a study's thesis values: shown in the table, never plotted
on our planning-time axis (a different quantity)."""
ROBOTS = ("robot1", "robot2", "robot3")


@dataclass(frozen=True)
class Study:
    """One parameter study: its settings in order and per-metric, per-robot summaries."""

    scenario: str
    planner: str
    block: str
    varied: tuple[str, ...]
    settings: tuple[Mapping[str, Any], ...]
    summaries: Mapping[str, Mapping[str, tuple[Summary, ...]]]
    thesis_table: str
    thesis: Mapping[str, Mapping[str, tuple[float, ...]]]

    def labels(self) -> list[str]:
        """x labels: ``key=value`` of the varied parameters, without the ``planner.`` prefix."""
        return [", ".join(f"{k.removeprefix('planner.')}={s.get(k)}" for k in self.varied) for s in self.settings]


def _settings_key(params: Mapping[str, Any], varied: Sequence[str]) -> tuple:
    """Sort numeric settings by value, others by their text."""
    return tuple((0, v, "") if isinstance(v, int | float) else (1, 0, str(v)) for v in (params.get(k) for k in varied))


def _thesis_rows(varied: Sequence[str], settings: Sequence[Mapping[str, Any]],
                 ref: Mapping[str, Any]) -> tuple[str, dict[str, dict[str, tuple[float, ...]]]]:
    """The thesis table matching the study and its values per metric and robot (empty if none)."""
    names = {k.removeprefix("planner.") for k in varied}
    if names == {"swarm_size"}:
        table, rows, key = "Table 4.1", {r["swarm"]: r for r in ref["swarm_size_study"]}, \
            (lambda s: s.get("planner.swarm_size"))
        fields = {"planned_length_m": "length", THESIS_TIME: "time"}
    elif names == {"bezier_points"}:
        table, rows, key = "Table 4.2", {r["points"]: r for r in ref["bezier_points_study"]}, \
            (lambda s: s.get("planner.bezier_points"))
        fields = {"turn_points_planned": "turns"}
    elif names and names <= {"w_start", "c1_start", "c2_start", "constant_coefficients"}:
        table = "Table 4.3"
        rows = {(float(r["c1"]), float(r["c2"]), float(r["w"])): r for r in ref["coefficient_study"]}

        def key(s: Mapping[str, Any]) -> tuple:
            """(c1, c2, w) of a setting, as Table 4.3 lists them."""
            return tuple(float(s.get(f"planner.{k}", float("nan"))) for k in ("c1_start", "c2_start", "w_start"))
        fields = {"planned_length_m": "length", THESIS_TIME: "time"}
    else:
        return "", {}
    matched = [rows.get(key(s)) for s in settings]
    if not all(matched):
        return "", {}
    return table, {m: {r: tuple(float(row[f][i]) for row in matched) for i, r in enumerate(ROBOTS)}
                   for m, f in fields.items()}


def find_studies(observations: Sequence[RobotObservation], ref: Mapping[str, Any]) -> list[Study]:
    """Every parameter study in the planned layer, with the thesis' values where they match."""
    by_group: dict[tuple, dict[Cell, list[RobotObservation]]] = defaultdict(lambda: defaultdict(list))
    for o in observations:
        c = o.cell
        if c.layer == "planned":
            by_group[(c.scenario, c.planner, c.block, c.avoidance, c.coordination)][c].append(o)
    studies = []
    for (scen, planner, block, *_), cells in sorted(by_group.items()):
        if len(cells) < 2:
            continue
        params = {c: {k: json.loads(v) for k, v in c.params} for c in cells}
        keys = sorted({k for p in params.values() for k in p})
        varied = tuple(k for k in keys if len({json.dumps(p.get(k)) for p in params.values()}) > 1)
        order = sorted(cells, key=lambda c: _settings_key(params[c], varied))
        summaries = {
            m: {r: tuple(summarize([o.values[m] for o in cells[c] if o.robot == r and m in o.values]) for c in order)
                for r in sorted({o.robot for c in order for o in cells[c]})}
            for m in STUDY_METRICS
        }
        settings = tuple(params[c] for c in order)
        table, thesis = _thesis_rows(varied, settings, ref)
        studies.append(Study(scen, planner, block, varied, settings, summaries, table, thesis))
    return studies
