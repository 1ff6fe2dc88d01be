# The thesis' claims as data: each with the sentence it tests (quote), where it is made, its margin and
# why the margin has that size. `epso-sim report DIR` tests each per cell (claim x layer x map x robot) in
# every analysis (a reading of the unstated fitness term x a design), Holm across each analysis' family,
# plus an intersection-union verdict per claim over all its cells (docs/report.md "Verdicts").
# Margins: 1 % of the baseline's length or time is about 1 m or 1 s on the thesis' 80-125 m routes, the
# smallest difference the thesis itself reads as a difference (Table 4.1 calls 104.26 vs 104.97 m "only
# slight differences"); 1 turn point is the resolution of the count.

# --- Tables 4.6, 4.9, 4.12 and §4.4: EPSO against MPSO ---------------------------------------------------
- id: epso-shorter-planned
  statement: "EPSO plans shorter paths than MPSO (Tables 4.6, 4.9, 4.12: path length)"
  quote: >-
    it can be concluded that the EPSO algorithm outperforms the MPSO algorithm as it can generate pathways
    with shorter path lengths, travel using shorter execution time, and a lower number of turn points exist
    on the EPSO pathway for every robot in all three warehouse environments. (§4.4)
  candidate: epso
  baseline: mpso
  metric: planned_length_m
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01, reason: "about 1 m on 80-125 m routes; Table 4.1 calls 0.7 m 'slight'"}
  by_construction:
    designs: [shared]
    reason: >-
      shared design: epso's path is the Bezier curve of mpso's own waypoints, and a Bezier curve is never
      longer than its control polygon (the convex-hull property), so a shorter plan cannot fail to appear
- id: epso-shorter-driven
  statement: "Robots following EPSO paths drive shorter distances than MPSO's (Tables 4.6, 4.9, 4.12)"
  quote: "EPSO ... can generate pathways with shorter path lengths (§4.4)"
  candidate: epso
  baseline: mpso
  metric: executed_length_m
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01, reason: "about 1 m on 80-125 m routes"}
- id: epso-faster-computation-plus-travel
  statement: >-
    EPSO's computation + travel is shorter than MPSO's: the closest analogue of the thesis' "execution time"
    (its MATLAB wall time, computation and motion together; Tables 4.6, 4.9, 4.12)
  quote: "travel using shorter execution time (§4.4)"
  candidate: epso
  baseline: mpso
  metric: computation_plus_travel_s
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01, reason: "about 1 s of 80-125 s"}
- id: epso-faster-travel
  statement: "EPSO robots reach their goals sooner than MPSO's: simulated travel time, the motion part of the thesis' execution time"
  quote: "travel using shorter execution time (§4.4)"
  candidate: epso
  baseline: mpso
  metric: time_to_goal_s
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.01, reason: "about 1 s of 80-125 s"}
- id: epso-fewer-turns-planned
  statement: "EPSO paths have fewer turn points than MPSO's, thesis counting (Tables 4.6, 4.9, 4.12)"
  quote: "a lower number of turn points exist on the EPSO pathway for every robot (§4.4)"
  candidate: epso
  baseline: mpso
  metric: turn_points_planned
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1, reason: "one turn point, the count's resolution"}
- id: epso-fewer-turns-resampled
  statement: "EPSO paths have fewer turn points than MPSO's when both are resampled every 1 m of arc"
  quote: "a lower number of turn points exist on the EPSO pathway for every robot (§4.4)"
  candidate: epso
  baseline: mpso
  metric: turn_points_resampled
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1, reason: "one turn point, the count's resolution"}
- id: epso-fewer-turns-driven
  statement: "Robots following EPSO paths turn less while driving than MPSO's (1 m resampled)"
  quote: "a lower number of turn points exist on the EPSO pathway for every robot (§4.4)"
  candidate: epso
  baseline: mpso
  metric: turn_points_executed
  better: lower
  per: [scenario, robot]
  margin: {absolute: 1, reason: "one turn point, the count's resolution"}

# --- energy (abstract, §1, §3.4.3) ----------------------------------------------------------------------
- id: epso-conserves-energy
  statement: "EPSO robots spend less wheel energy (∫|τ·ω|dt) than MPSO's"
  quote: >-
    This project develops an enhanced PSO algorithm (EPSO) for smooth trajectory generation of MRS, aiming to
    reduce path length, execution time, and turn points, thereby increasing efficiency and conserving energy.
    (abstract)
  candidate: epso
  baseline: mpso
  metric: energy_j
  better: lower
  per: [scenario, robot]
  margin: {relative: 0.03, reason: "absolute energies are good to about ±3 % at the 4 ms step (docs/trials.md)"}

# --- safety (abstract; §4.3, Figure 4.25) ---------------------------------------------------------------
- id: epso-robots-do-not-collide
  kind: safety
  statement: "Robots on EPSO paths never touch one another (robot-robot contacts, every run)"
  quote: >-
    when both robots detect each other within their sensor range, they will turn their headings to other
    directions to find a space to move forward so that both robots will not collide with each other. (§4.3)
  candidate: epso
  metric: robot_contacts
  max_rate: 0.2
  per: []   # the claim is about every robot on every map: one pooled contact rate per layer and analysis
  layers: [kinematic, physics]
- id: epso-collision-avoidance-achievable
  kind: safety
  statement: "Robots on EPSO paths do not touch shelves or walls (shelf contacts, every run)"
  quote: >-
    Collision avoidance is achievable through careful coordination of robot trajectories, preventing
    collisions and improving MRS safety. (abstract)
  candidate: epso
  metric: shelf_contacts
  max_rate: 0.2
  per: []   # the claim is about every robot on every map: one pooled contact rate per layer and analysis
  layers: [kinematic, physics]

# --- Table 4.1: swarm size --------------------------------------------------------------------------------
- id: swarm-size-length-insensitive
  kind: trend
  statement: "EPSO's path length barely changes between swarm sizes 20 and 150 (Table 4.1)"
  quote: >-
    the average path length for all three robots will only have slight differences for different swarm
    sizes. (§4.2.1)
  candidate: epso
  metric: planned_length_m
  parameter: planner.swarm_size
  expect: flat
  block: swarm-size
  margin: {relative: 0.02, reason: "Table 4.1's own spread across sizes is 0.7-1.1 % ('slight'); 2 % is twice it"}
- id: swarm-size-time-grows
  kind: trend
  statement: "EPSO's computation grows with the swarm size (Table 4.1; ours: planning time, computation only)"
  quote: >-
    as swarm size increases, the average execution time for all three robots also increases. (§4.2.1)
  candidate: epso
  metric: planning_time_s
  parameter: planner.swarm_size
  expect: increasing
  block: swarm-size
  margin: {relative: 0.1, reason: "a 10 % rise over 20-150 particles; the thesis' rises 200 %"}

# --- Table 4.2: Bezier (control) points -------------------------------------------------------------------
- id: bezier-points-fewer-turns
  kind: trend
  statement: "EPSO's turn points fall as the number of Bezier points rises from 20 to 200 (Table 4.2)"
  quote: >-
    there is a decrease in the average number of turn points in the pathway as the number of control points
    increases. (§4.2.2)
  candidate: epso
  metric: turn_points_planned
  parameter: planner.bezier_points
  expect: decreasing
  block: bezier-points
  margin: {absolute: 1, reason: "one turn point over the range"}
- id: bezier-points-100-suffice
  kind: trend
  statement: "200 Bezier points give no fewer turn points than 100 (Table 4.2: 100 are enough)"
  quote: >-
    it has been concluded that using a control point of 100 is already enough to generate a smooth
    trajectory with the lowest turn points in the environment. (§4.2.2)
  candidate: epso
  metric: turn_points_planned
  parameter: planner.bezier_points
  values: [100, 200]
  expect: flat
  block: bezier-points
  margin: {absolute: 1, reason: "one turn point: Table 4.2's 100 and 200 differ by at most 1"}

# --- Table 4.3: inertia weight and acceleration coefficients ---------------------------------------------
- id: omega-high-longer-c1
  kind: trend
  statement: "With c1 = 2, c2 = 0 the high ω (1.2) gives longer paths than the low ω (0.4) (Table 4.3, §4.2.3)"
  quote: >-
    a high c1 value, a low c2 value, and a low ω value result in shorter path length than a configuration
    with a high c1, a low c2, and a high ω value. (§4.2.3)
  candidate: epso
  metric: planned_length_m
  parameter: planner.w_start
  where: {planner.c1_start: 2.0}
  expect: increasing
  block: coefficients
  margin: {relative: 0.01, reason: "about 1 m on 80-105 m routes"}
- id: omega-high-shorter-c2
  kind: trend
  statement: "With c1 = 0, c2 = 2 the high ω (1.2) gives shorter paths than the low ω (0.4) (Table 4.3, §4.2.3)"
  quote: >-
    When a PSO algorithm with a low c1, a high c2, and a high ω value is analysed, it is found to have a
    shorter path length and a lower execution time than an algorithm with a low c1, a high c2, and a low ω
    value. (§4.2.3)
  candidate: epso
  metric: planned_length_m
  parameter: planner.w_start
  where: {planner.c1_start: 0.0}
  expect: decreasing
  block: coefficients
  margin: {relative: 0.01, reason: "about 1 m on 80-105 m routes"}
- id: linear-omega-beats-constant
  kind: setting
  statement: >-
    The linearly decreasing ω (0.95 -> 0.4, with c1 2 -> 0.5 and c2 0.5 -> 2) gives shorter paths than the
    best constant setting of Table 4.3 (c1 = 0, c2 = 2, ω = 1.2)
  quote: >-
    Hence, it concludes that PSO should use a linearly decreasing inertia weight approach, whereby the value
    of ω begins at 0.95 and steadily decreases to 0.4 over iterations. (§4.2.3)
  candidate: epso
  metric: planned_length_m
  better: lower
  candidate_params: {planner.constant_coefficients: false}
  baseline_params: {planner.constant_coefficients: true, planner.c1_start: 0.0, planner.c2_start: 2.0, planner.w_start: 1.2}
  block: coefficients
  margin: {relative: 0.01, reason: "about 1 m on 80-105 m routes"}
