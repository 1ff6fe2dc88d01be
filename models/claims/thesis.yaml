# The thesis' claims as data (thesis §4.3 and §4.4: "the EPSO algorithm outperforms the MPSO
# algorithm as it can generate pathways with shorter path lengths, travel using shorter execution
# time, and a lower number of turn points ... for every robot in all three warehouse environments").
# `epso-sim report DIR` tests each claim per scenario and robot, separately for planned, kinematic
# and physics results, with Holm's correction across this file (docs/report.md).
- id: epso-shorter-planned
  statement: "EPSO plans shorter paths than MPSO (Tables 4.6, 4.9, 4.12: path length)"
  candidate: epso
  baseline: mpso
  metric: planned_length_m
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01}
- id: epso-shorter-driven
  statement: "Robots following EPSO paths drive shorter distances than MPSO's (Tables 4.6, 4.9, 4.12)"
  candidate: epso
  baseline: mpso
  metric: executed_length_m
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01}
- id: epso-faster-travel
  statement: >-
    EPSO robots reach their goals sooner than MPSO's (the thesis' "execution time", Tables 4.6,
    4.9, 4.12; ours is simulated travel time, the motion part of what the thesis measured)
  candidate: epso
  baseline: mpso
  metric: time_to_goal_s
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01}
- id: epso-fewer-turns-planned
  statement: "EPSO paths have fewer turn points than MPSO's, thesis counting (Tables 4.6, 4.9, 4.12)"
  candidate: epso
  baseline: mpso
  metric: turn_points_planned
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1}
- id: epso-fewer-turns-resampled
  statement: "EPSO paths have fewer turn points than MPSO's when both are resampled every 1 m of arc"
  candidate: epso
  baseline: mpso
  metric: turn_points_resampled
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1}
- id: epso-fewer-turns-driven
  statement: "Robots following EPSO paths turn less while driving than MPSO's (1 m resampled)"
  candidate: epso
  baseline: mpso
  metric: turn_points_executed
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1}
