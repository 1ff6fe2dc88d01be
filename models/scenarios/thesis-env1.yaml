# Thesis Environment 1 (Appendix A, Environment(1)): warehouse with three shelves,
# a loading station (bottom left) and two unloading stations (right).
# MATLAB obs(r1:r2, c1:c2) -> box min [c1-1, 100-r2], max [c2, 101-r1] (docs/design.md).
name: thesis-env1
description: "Thesis environment 1: rectangular and L-shaped shelves, loading and unloading stations"
world: {width: 100, height: 100, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: shelf-1, min: [29, 60], max: [35, 81], height: 2.0}          # obs(20:40, 30:35)
  - {kind: box, name: shelf-2a, min: [59, 60], max: [65, 81], height: 2.0}         # obs(20:40, 60:65)
  - {kind: box, name: shelf-2b, min: [59, 20], max: [65, 41], height: 2.0}         # obs(60:80, 60:65)
  - {kind: box, name: shelf-2c, min: [59, 75], max: [75, 81], height: 2.0}         # obs(20:25, 60:75)
  - {kind: box, name: unloading-1, min: [94, 60], max: [100, 81], height: 1.2}     # obs(20:40, 95:end)
  - {kind: box, name: unloading-2, min: [94, 20], max: [100, 41], height: 1.2}     # obs(60:80, 95:end)
  - {kind: box, name: loading-a, min: [0, 25], max: [20, 36], height: 1.2}         # obs(65:75, 1:20)
  - {kind: box, name: loading-b, min: [19, 20], max: [25, 41], height: 1.2}        # obs(60:80, 20:25)
robots:                                                                            # Table 4.5
  - {name: robot1, start: [90, 50], goal: [10, 10]}
  - {name: robot2, start: [10, 50], goal: [90, 10]}
  - {name: robot3, start: [10, 90], goal: [90, 90]}
