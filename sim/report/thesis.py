"""Against the thesis: its tables (reference/thesis-results.yaml) beside our means, and the
report's own tests run on the thesis' per-run tables (Tables 4.7-4.8, 4.10-4.11, 4.13-4.14).

The thesis' "execution time" is the wall-clock time of its MATLAB simulation, which mixes the
swarm's computation with the robots' motion (it grows with swarm size at constant length,
Table 4.1). We keep two separate quantities, travel time (``time_to_goal_s``, simulated) and
planning time (``planning_time_s``, computation); each is set beside it under its own label.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from epso.files import read_yaml
from epso.paths import THESIS_RESULTS
from sim.report.observations import RobotObservation
from sim.report.stats import Summary, summarize
from sim.report.verdicts import Comparison, adjust, compare, margin_tests, verdict

ENVS = {"thesis-env1": "env1", "thesis-env2": "env2", "thesis-env3": "env3"}
ROBOTS = ("robot1", "robot2", "robot3")
THESIS_MARGIN = 0.01
"""Equivalence margin for the thesis' own tests: 1% of the baseline mean (length and time)."""
EXECUTION_TIME = "\"execution time\": the wall-clock time of its MATLAB simulation, computation and motion together"

# (thesis quantity, our metric, layers where ours exists, our label)
PAIRS: tuple[tuple[str, str, tuple[str, ...], str], ...] = (
    ("length", "planned_length_m", ("planned",), "planned length"),
    ("length", "executed_length_m", ("kinematic", "physics"), "driven length"),
    ("turns", "turn_points_planned", ("planned",), "turn points (thesis counting)"),
    ("time", "computation_plus_travel_s", ("kinematic", "physics"),
     "computation + travel: the closest analogue of its execution time (still not MATLAB wall time)"),
    ("time", "time_to_goal_s", ("kinematic", "physics"), "travel time (sim), not the same quantity"),
    ("time", "planning_time_s", ("planned",), "planning time (computation), not the same quantity"),
)


@dataclass(frozen=True)
class SideRow:
    """One of our means beside the thesis' mean for a map, planner, robot and quantity."""

    env: str
    planner: str
    robot: str
    quantity: str
    ours_label: str
    layer: str
    thesis_mean: float
    ours: Summary

    @property
    def ratio(self) -> float:
        """Our mean over the thesis' mean (NaN without both)."""
        return self.ours.mean / self.thesis_mean if self.thesis_mean and self.ours.n else float("nan")


@dataclass(frozen=True)
class OwnTest:
    """The report's test of "epso better than mpso" on the thesis' own per-run values."""

    env: str
    robot: str
    quantity: str
    thesis_says: str
    comparison: Comparison
    margin: float
    p_better_adj: float
    verdict: str
    distinct: tuple[int, int] = (5, 5)
    """Distinct values among epso's and mpso's runs: repeated exact values mean fewer effective runs."""

    @property
    def note(self) -> str:
        """The effective-n caveat where the thesis' runs repeat exact values."""
        n = (self.comparison.n_candidate, self.comparison.n_baseline)
        if self.distinct == n:
            return ""
        return (f"runs repeat exact values: {self.distinct[0]}/{n[0]} epso, {self.distinct[1]}/{n[1]} mpso distinct; "
                "the effective n is smaller and the test overstates its confidence")


def load_reference(path: Path = THESIS_RESULTS) -> dict[str, Any]:
    """The project's copy of the thesis' tables."""
    return read_yaml(path, what="thesis tables")


def side_by_side(observations: Sequence[RobotObservation], ref: Mapping[str, Any]) -> list[SideRow]:
    """Our default-parameter means on thesis-env1..3 beside the thesis' Tables 4.6, 4.9, 4.12."""
    values: dict[tuple, list[float]] = defaultdict(list)
    for o in observations:
        c = o.cell
        if c.scenario in ENVS and not c.params and c.planner in ("mpso", "epso"):
            for _, metric, layers, _ in PAIRS:
                if c.layer in layers:  # an entry even without a value, so n = 0 shows
                    values[(ENVS[c.scenario], c.planner, o.robot, metric, c.layer)]
            for metric, v in o.values.items():
                values[(ENVS[c.scenario], c.planner, o.robot, metric, c.layer)].append(v)
    rows = []
    for env in ("env1", "env2", "env3"):
        means = ref["comparison"][env]["mean"]
        for planner in ("mpso", "epso"):
            for i, robot in enumerate(ROBOTS):
                for qty, metric, layers, label in PAIRS:
                    for layer in layers:
                        vals = values.get((env, planner, robot, metric, layer))
                        if vals is not None:
                            rows.append(SideRow(env, planner, robot, qty, label, layer,
                                                float(means[planner][qty][i]), summarize(vals)))
    return rows


def own_tests(ref: Mapping[str, Any]) -> list[OwnTest]:
    """Welch tests of "epso < mpso" on each map, robot and quantity of the thesis' per-run
    tables (runs are separate simulations, so unpaired), Holm across the 18, 1% margin."""
    pending = []
    for env in ("env1", "env2", "env3"):
        runs, means = ref["comparison"][env]["runs"], ref["comparison"][env]["mean"]
        for qty in ("length", "time"):
            for i, robot in enumerate(ROBOTS):
                c = {k: row[i] for k, row in enumerate(runs["epso"][qty])}
                b = {("m", k): row[i] for k, row in enumerate(runs["mpso"][qty])}
                says = "epso lower" if means["epso"][qty][i] < means["mpso"][qty][i] else "epso higher"
                pending.append((env, robot, qty, says, compare(c, b, "lower")))
    out = []
    margins = [THESIS_MARGIN * abs(p[4].mean_baseline) for p in pending]
    adjusted = adjust([margin_tests(p[4], m) for p, m in zip(pending, margins, strict=True)])
    for (env, robot, qty, says, comp), margin, a in zip(pending, margins, adjusted, strict=True):
        runs = ref["comparison"][env]["runs"]
        i = ROBOTS.index(robot)
        distinct = tuple(len({row[i] for row in runs[pl][qty]}) for pl in ("epso", "mpso"))
        out.append(OwnTest(env, robot, qty, says, comp, margin, a.superior, verdict(comp, a, 1.0, 1.0), distinct))
    return out
