# The thesis' study (chapter 4), run by `epso-sim reproduce`. `--runs N` sets every block's
# seeds to 0..N-1 (the thesis ran 5 comparison runs and 3 per parameter setting).
name: thesis
description: >-
  EPSO thesis chapter 4: the comparison of Tables 4.6-4.14 on the three warehouse maps,
  driven kinematically and under MuJoCo, and the parameter studies of Tables 4.1-4.3.
blocks:
  - name: comparison
    description: Tables 4.6-4.14 and Figures 4.19-4.20 - env1-3, thesis planners, ours, OMPL baselines
    scenarios: [thesis-env1, thesis-env2, thesis-env3]
    planners: [mpso, epso, epso-safe]
    optional_planners: [rrt-star, bit-star, prm-star]   # OMPL baselines, when registered
    seeds: 5
    dynamics: [plan, kinematic, mujoco]   # plan: the plan's own record (validity, metrics); one plan per group
    avoidance: [yield]
    record: none

  # Tables 4.1-4.3 are planning figures (path length, computation time, turn points), so the
  # parameter studies plan only: `dynamics: plan` stores the plan's metrics without driving.
  - name: swarm-size
    description: Table 4.1 / Figure 4.1 - EPSO swarm size on env1
    scenarios: [thesis-env1]
    planners: [epso]
    seeds: 3
    dynamics: [plan]
    grid: {planner.swarm_size: [20, 50, 80, 100, 150]}

  - name: bezier-points
    description: Table 4.2 - EPSO Bezier curve points (turn points at a 5 degree threshold) on env1
    scenarios: [thesis-env1]
    planners: [epso]
    seeds: 3
    dynamics: [plan]
    grid: {planner.bezier_points: [20, 50, 75, 100, 200]}

  - name: coefficients
    description: Table 4.3 - constant c1, c2 and w instead of the linear schedules, on env1
    scenarios: [thesis-env1]
    planners: [epso]
    seeds: 3
    dynamics: [plan]
    params: {planner.constant_coefficients: true}
    cases:
      - {planner.c1_start: 2.0, planner.c2_start: 0.0, planner.w_start: 0.4}
      - {planner.c1_start: 2.0, planner.c2_start: 0.0, planner.w_start: 1.2}
      - {planner.c1_start: 0.0, planner.c2_start: 2.0, planner.w_start: 0.4}
      - {planner.c1_start: 0.0, planner.c2_start: 2.0, planner.w_start: 1.2}
      - {planner.constant_coefficients: false}   # the linear schedules, for the claim that they beat the constants
