# Thesis Environment 2 (Appendix A, Environment(2)): L-shaped shelves, a round shelf at
# the centre, a square shelf and a long rectangular shelf with feet.
# MATLAB obs(r1:r2, c1:c2) -> box min [c1-1, 100-r2], max [c2, 101-r1] (docs/design.md);
# the round shelf (cells within 5 of cell (50, 50)) is the disc centred at (49.5, 50.5).
name: thesis-env2
description: "Thesis environment 2: L-shaped shelves, a round shelf at the centre"
world: {width: 100, height: 100, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: loading-a, min: [9, 20], max: [15, 41], height: 1.2}         # obs(60:80, 10:15)
  - {kind: box, name: loading-b, min: [0, 25], max: [10, 36], height: 1.2}         # obs(65:75, 1:10)
  - {kind: box, name: unloading-a, min: [84, 60], max: [90, 81], height: 1.2}      # obs(20:40, 85:90)
  - {kind: box, name: unloading-b, min: [89, 65], max: [100, 76], height: 1.2}     # obs(25:35, 90:end)
  - {kind: box, name: shelf-1a, min: [19, 60], max: [25, 81], height: 2.0}         # obs(20:40, 20:25)
  - {kind: box, name: shelf-1b, min: [24, 75], max: [40, 81], height: 2.0}         # obs(20:25, 25:40)
  - {kind: box, name: shelf-2a, min: [94, 20], max: [100, 41], height: 2.0}        # obs(60:80, 95:end)
  - {kind: box, name: shelf-2b, min: [84, 20], max: [95, 26], height: 2.0}         # obs(75:80, 85:95)
  - {kind: circle, name: round-shelf, center: [49.5, 50.5], radius: 5.0, height: 2.0}
  - {kind: box, name: shelf-4, min: [59, 70], max: [70, 81], height: 2.0}          # obs(20:30, 60:70)
  - {kind: box, name: shelf-5a, min: [34, 15], max: [65, 21], height: 2.0}         # obs(80:85, 35:65)
  - {kind: box, name: shelf-5b, min: [34, 20], max: [40, 26], height: 2.0}         # obs(75:80, 35:40)
  - {kind: box, name: shelf-5c, min: [59, 20], max: [65, 26], height: 2.0}         # obs(75:80, 60:65)
robots:                                                                            # Table 4.5
  - {name: robot1, start: [90, 50], goal: [10, 10]}
  - {name: robot2, start: [10, 50], goal: [90, 10]}
  - {name: robot3, start: [10, 90], goal: [90, 90]}
