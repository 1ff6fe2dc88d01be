# The robustness study (issue 24): does the planner ranking survive real robots? thesis-env1 driven
# under MuJoCo at four realism levels (none, nominal, double = 2x nominal, harsh; sim.realism
# presets) with the ekf estimate, and at three actor densities (no actors, thesis-env1-people:
# 2 people + a forklift, thesis-env1-crowd: 6 people + 2 forklifts) at nominal.
# Run: epso-sim sweep models/sweeps/robustness.yaml --out runs/robustness --workers 2
#      epso-sim report runs/robustness   (section "Robustness")
name: robustness
description: >-
  thesis-env1, thesis planners and the OMPL bit-star baseline, three seeds, MuJoCo, yield:
  realism none/nominal/double/harsh with the ekf estimate, and actor density 0/3/8 at nominal.
blocks:
  - name: realism-levels
    description: every realism preset, ekf localisation (at none the ekf reads perfect sensors)
    scenarios: [thesis-env1]
    planners: [mpso, epso, epso-safe]
    optional_planners: [bit-star]
    seeds: 3
    dynamics: [mujoco]
    avoidance: [yield]
    params: {realism.localisation: ekf}
    grid: {realism.preset: [none, nominal, double, harsh]}
  - name: actor-density
    description: nominal realism and ekf with no actors, 3 actors and 8 actors in the main aisle
    scenarios: [models/realism/thesis-env1-people.yaml, models/realism/thesis-env1-crowd.yaml]   # from the repository root
    planners: [mpso, epso, epso-safe]
    optional_planners: [bit-star]
    seeds: 3
    dynamics: [mujoco]
    avoidance: [yield]
    params: {realism.localisation: ekf, realism.preset: nominal}
