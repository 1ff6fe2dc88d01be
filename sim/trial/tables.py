"""Trial results as text: the side-by-side table the ``trial`` command prints."""

from __future__ import annotations

from collections.abc import Sequence

from sim.trial.result import TrialResult


def results_table(results: Sequence[TrialResult]) -> str:
    """A short text table, one column per trial (planners side by side), rows per robot metric."""
    if not results:
        return ""
    head = results[0]
    lines = [f"{head.scenario} seed {head.seed}: dynamics {head.dynamics}, avoidance "
             f"{head.parameters['avoidance']['mode']}"]
    rows: list[tuple[str, list[str]]] = [
        ("planner", [r.planner for r in results]),
        ("status", [r.status for r in results]),
        ("sim time (s)", [f"{r.sim_time_s:.1f}" for r in results]),
        ("wall time (s)", [f"{r.wall_time_s:.2f}" for r in results]),
        ("planning time (s)", [f"{r.planning_time_s:.3f}" for r in results]),
        ("map set-up time (s)", [f"{r.setup_time_s:.3f}" for r in results]),
    ]
    for i, name in enumerate(rb.name for rb in head.robots):
        rs = [r.robots[i] for r in results]
        rows += [
            (f"{name} reached", ["yes" if x.reached else "no" for x in rs]),
            (f"{name} time (s)", ["-" if x.time_to_goal_s is None else f"{x.time_to_goal_s:.1f}" for x in rs]),
            (f"{name} path/driven (m)", [
                f"{(x.smoothed_length_m or x.planned_length_m):.1f}/{x.executed_length_m:.1f}" for x in rs]),
            (f"{name} turns plan/driven", [f"{x.turn_points_planned}/{x.turn_points_executed}" for x in rs]),
            (f"{name} track rms/max (m)", [
                f"{x.tracking_error_rms_m:.2f}/{x.tracking_error_max_m:.2f}" for x in rs]),
            (f"{name} min clear/sep (m)", [f"{x.min_clearance_m:.2f}/{x.min_robot_separation_m:.2f}" for x in rs]),
            (f"{name} contacts shelf/robot", [f"{x.shelf_contacts}/{x.robot_contacts}" for x in rs]),
            (f"{name} energy (J)", [f"{x.energy_j:.0f}" for x in rs]),
        ]
    w0 = max(len(k) for k, _ in rows)
    widths = [max(len(v[j]) for _, v in rows) for j in range(len(results))]
    for key, values in rows:
        cells = "  ".join(f"{v:>{widths[j]}}" for j, v in enumerate(values))
        lines.append(f"{key:<{w0}}  {cells}")
    return "\n".join(lines)
