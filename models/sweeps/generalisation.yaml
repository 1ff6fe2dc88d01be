# The unseen-floor benchmark (issue 13): does a planner's result survive layouts it was not
# tuned on? 50 generated warehouse floors and 50 thesis maps with fresh start/goal pairs,
# 3-8 robots, every planner, under MuJoCo. Floors are the replicates: each floor seed is its
# own layout (warehouse) or task set (thesis-pairs), seeded independently of the planner
# seed, and the report treats floors of one family cell as replicates. Two planner seeds per
# floor let the spread across floors be set against the spread across seeds.
# Run alone: epso-sim sweep models/sweeps/generalisation.yaml --out runs/generalisation --workers 2
# or with the thesis study: epso-sim reproduce --with-generated --out runs/thesis
name: generalisation
description: >-
  Unseen floors: 50 warehouse floors (epso.generate warehouse, floor seeds 0-49) and 50
  thesis-pairs scenarios (thesis-env1..3 with random start/goal pairs, floor seeds 0-49),
  3-8 robots, every planner, MuJoCo.
blocks:
  - name: unseen-warehouse
    description: 50 generated warehouse floors, 3-8 robots (disjoint floor seeds, so 50 distinct layouts)
    families:
      - {family: warehouse, params: {robots: 3}, floor_seeds: {start: 0, count: 9}}
      - {family: warehouse, params: {robots: 4}, floor_seeds: {start: 9, count: 9}}
      - {family: warehouse, params: {robots: 5}, floor_seeds: {start: 18, count: 8}}
      - {family: warehouse, params: {robots: 6}, floor_seeds: {start: 26, count: 8}}
      - {family: warehouse, params: {robots: 7}, floor_seeds: {start: 34, count: 8}}
      - {family: warehouse, params: {robots: 8}, floor_seeds: {start: 42, count: 8}}
    planners: [mpso, epso, epso-safe]
    optional_planners: [rrt-star, bit-star, prm-star]   # OMPL baselines, when registered
    seeds: 2
    dynamics: [mujoco]
    avoidance: [yield]
    record: none
    runs: false          # reproduce --runs N leaves the benchmark's size alone

  - name: unseen-thesis-pairs
    description: 50 thesis-map task sets, 3-8 robots, the three maps in turn
    families:
      - {family: thesis-pairs, params: {robots: 3, map: thesis-env1}, floor_seeds: {start: 0, count: 9}}
      - {family: thesis-pairs, params: {robots: 4, map: thesis-env2}, floor_seeds: {start: 9, count: 9}}
      - {family: thesis-pairs, params: {robots: 5, map: thesis-env3}, floor_seeds: {start: 18, count: 8}}
      - {family: thesis-pairs, params: {robots: 6, map: thesis-env1}, floor_seeds: {start: 26, count: 8}}
      - {family: thesis-pairs, params: {robots: 7, map: thesis-env2}, floor_seeds: {start: 34, count: 8}}
      - {family: thesis-pairs, params: {robots: 8, map: thesis-env3}, floor_seeds: {start: 42, count: 8}}
    planners: [mpso, epso, epso-safe]
    optional_planners: [rrt-star, bit-star, prm-star]
    seeds: 2
    dynamics: [mujoco]
    avoidance: [yield]
    record: none
    runs: false
