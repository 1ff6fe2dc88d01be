"""Trial results as text: the side-by-side table the ``trial`` command prints."""

from __future__ import annotations

from collections.abc import Sequence

from sim.trial.result import RobotResult, TrialResult

TABLE_ROBOTS = 16
"""Beyond this many robots the table summarises the fleet instead of listing every robot."""


def _fleet_rows(results: Sequence[TrialResult]) -> list[tuple[str, list[str]]]:
    """Fleet summary rows: robots reached, contacts, separation and clearance, times, MAPF numbers."""
    def ex(r: TrialResult, key: str) -> str:
        v = (r.execution or {}).get(key)
        return "-" if v is None else f"{v:g}" if isinstance(v, float) else str(v)

    return [
        ("robots reached", [f"{sum(x.reached for x in r.robots)}/{len(r.robots)}" for r in results]),
        ("contacts shelf/robot", [f"{sum(x.shelf_contacts for x in r.robots)}/{sum(x.robot_contacts for x in r.robots)}"
                                  for r in results]),
        ("min clear/sep (m)", [f"{min(x.min_clearance_m for x in r.robots):.2f}/"
                               f"{min(x.min_robot_separation_m for x in r.robots):.2f}" for r in results]),
        ("makespan (s)", ["-" if r.makespan_s is None else f"{r.makespan_s:.1f}" for r in results]),
        ("sum of costs (s)", ["-" if r.sum_of_travel_s is None else f"{r.sum_of_travel_s:.1f}" for r in results]),
        ("plan cost (steps)", [ex(r, "plan_cost_steps") for r in results]),
        ("throughput (goals/min)", [ex(r, "throughput_goals_per_min") for r in results]),
        ("waiting mean/max (s)", [f"{ex(r, 'waiting_s_mean')}/{ex(r, 'waiting_s_max')}" for r in results]),
        ("loop CPU (s)", [f"{r.loop_cpu_s:.1f}" for r in results]),
    ]


def _realism_rows(name: str, robots: Sequence[RobotResult]) -> list[tuple[str, list[str]]]:
    """A realism trial's rows for one robot (none when no trial has a navigation block, so the perfect robot's
    table is unchanged): the estimate's error against the truth and the contacts with actors."""
    if not any(x.navigation for x in robots):
        return []
    nav = [x.navigation or {} for x in robots]
    return [
        (f"{name} localisation rms/max (m)", [
            f"{n['localisation_rms_m']:.2f}/{n['localisation_max_m']:.2f}" if n else "-" for n in nav]),
        (f"{name} actor contacts", [str(n["actor_contacts"]) if n else "-" for n in nav]),
    ]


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
    if len(head.robots) > TABLE_ROBOTS:
        rows += _fleet_rows(results)
    listed = [] if len(head.robots) > TABLE_ROBOTS else [rb.name for rb in head.robots]
    for i, name in enumerate(listed):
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
        rows += _realism_rows(name, rs)
    w0 = max(len(k) for k, _ in rows)
    widths = [max(len(v[j]) for _, v in rows) for j in range(len(results))]
    for key, values in rows:
        cells = "  ".join(f"{v:>{widths[j]}}" for j, v in enumerate(values))
        lines.append(f"{key:<{w0}}  {cells}")
    return "\n".join(lines)
