# Thesis Environment 3 (Appendix A, Environment(3)): thin shelves around a large round
# shelf, a loading station (left) and an unloading station (right).
# MATLAB obs(r1:r2, c1:c2) -> box min [c1-1, 100-r2], max [c2, 101-r1] (docs/design.md);
# the round shelf (cells within 7 of cell (50, 50)) is the disc centred at (49.5, 50.5).
name: thesis-env3
description: "Thesis environment 3: thin shelves around a large round shelf"
world: {width: 100, height: 100, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: loading-a, min: [19, 25], max: [23, 41], height: 1.2}        # obs(60:75, 20:23)
  - {kind: box, name: loading-b, min: [0, 30], max: [20, 36], height: 1.2}         # obs(65:70, 1:20)
  - {kind: box, name: shelf-1, min: [19, 60], max: [23, 81], height: 2.0}          # obs(20:40, 20:23)
  - {kind: box, name: shelf-2, min: [76, 60], max: [80, 81], height: 2.0}          # obs(20:40, 77:80)
  - {kind: box, name: shelf-3, min: [76, 20], max: [80, 41], height: 2.0}          # obs(60:80, 77:80)
  - {kind: box, name: shelf-4, min: [39, 20], max: [60, 24], height: 2.0}          # obs(77:80, 40:60)
  - {kind: box, name: shelf-5, min: [39, 77], max: [60, 81], height: 2.0}          # obs(20:23, 40:60)
  - {kind: box, name: unloading, min: [94, 20], max: [100, 41], height: 1.2}       # obs(60:80, 95:end)
  - {kind: circle, name: round-shelf, center: [49.5, 50.5], radius: 7.0, height: 2.0}
robots:                                                                            # Table 4.5
  - {name: robot1, start: [90, 50], goal: [10, 10]}
  - {name: robot2, start: [10, 50], goal: [90, 10]}
  - {name: robot3, start: [10, 90], goal: [90, 90]}
