# Does the thesis' method hold up against established planners? "EPSO beats MPSO" means little
# if both lose to RRT*. Test with `epso-sim report DIR --claims models/claims/baselines.yaml` on a
# store that ran the OMPL baselines (the thesis sweep's comparison block does when they are registered).
- id: epso-safe-shorter-than-bit-star
  statement: "Our epso-safe plans are no longer than BIT*'s (OMPL, simplified)"
  candidate: epso-safe
  baseline: bit-star
  metric: planned_length_m
  better: lower
- id: epso-safe-drives-shorter-than-bit-star
  statement: "Robots on epso-safe paths drive no further than on BIT*'s"
  candidate: epso-safe
  baseline: bit-star
  metric: executed_length_m
  better: lower
- id: epso-safe-faster-than-rrt-star
  statement: "Robots on epso-safe paths arrive sooner than on RRT*'s"
  candidate: epso-safe
  baseline: rrt-star
  metric: time_to_goal_s
  better: lower
- id: epso-safe-fewer-turns-than-prm-star
  statement: "epso-safe paths turn less than PRM*'s (1 m resampled, the same counting for both)"
  candidate: epso-safe
  baseline: prm-star
  metric: turn_points_resampled
  better: lower
- id: epso-shorter-than-rrt-star
  statement: "The thesis' EPSO plans shorter paths than RRT*"
  candidate: epso
  baseline: rrt-star
  metric: planned_length_m
  better: lower
