# The robustness study (issue 24): does the planner ranking survive real robots? thesis-env1 driven
# under MuJoCo at four realism levels (none = the perfect robot on the true pose; nominal,
# double = 2x nominal and harsh with the ekf estimate; sim.realism presets), and at three actor densities (no actors, thesis-env1-people:
# 2 people + a forklift, thesis-env1-crowd: 6 people + 2 forklifts) at nominal.
# Run: epso-sim sweep models/sweeps/robustness.yaml --out runs/robustness --workers 2
#      epso-sim report runs/robustness   (section "Robustness")
name: robustness
description: >-
  thesis-env1, thesis planners and the OMPL bit-star baseline, three seeds, MuJoCo, yield:
  realism none (truth) / nominal / double / harsh (ekf), and actor density 0/3/8 at nominal.
blocks:
  - name: realism-levels
    description: the perfect robot (none, truth) and every other realism preset with the ekf estimate
    scenarios: [thesis-env1]
    planners: [mpso, epso, epso-safe]
    optional_planners: [bit-star]
    seeds: 3
    dynamics: [mujoco]
    avoidance: [yield]
    cases:
      - {realism.preset: none, realism.localisation: truth}   # today's perfect robot
      - {realism.preset: nominal, realism.localisation: ekf}
      - {realism.preset: double, realism.localisation: ekf}
      - {realism.preset: harsh, realism.localisation: ekf}
  - name: actor-density
    description: nominal realism and ekf with no actors, 3 actors and 8 actors in the main aisle
    scenarios: [models/realism/thesis-env1-people.yaml, models/realism/thesis-env1-crowd.yaml]   # from the repository root
    planners: [mpso, epso, epso-safe]
    optional_planners: [bit-star]
    seeds: 3
    dynamics: [mujoco]
    avoidance: [yield]
    params: {realism.localisation: ekf, realism.preset: nominal}
