# Two robots swap ends through a 28 m corridor 1.5 m wide with no passing place at all:
# no order or timing lets them pass; planned coordination must say so (a deadlock).
name: corridor-deadlock
description: "Corridor swap with no passing place: the two robots deadlock"
world: {width: 30, height: 9, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: wall-south, min: [1, 1], max: [29, 3.75], height: 2.0}
  - {kind: box, name: wall-north, min: [1, 5.25], max: [29, 8], height: 2.0}
robots:
  - {name: robot-a, start: [2.5, 4.5], goal: [27.5, 4.5]}
  - {name: robot-b, start: [27.5, 4.5], goal: [2.5, 4.5]}
