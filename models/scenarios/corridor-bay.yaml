# Two robots swap ends through a 28 m corridor 1.5 m wide with one passing bay
# (2.5 m wide, 2.25 m deep) off-centre, nearer robot-a's end: one of them must wait in it.
name: corridor-bay
description: "Corridor swap: two robots, a 1.5 m corridor, one passing bay"
world: {width: 30, height: 9, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: wall-south, min: [1, 1], max: [29, 3.75], height: 2.0}
  - {kind: box, name: wall-north-a, min: [1, 5.25], max: [9, 8], height: 2.0}
  - {kind: box, name: bay-back, min: [9, 7.5], max: [11.5, 8], height: 2.0}
  - {kind: box, name: wall-north-b, min: [11.5, 5.25], max: [29, 8], height: 2.0}
robots:
  - {name: robot-a, start: [2.5, 4.5], goal: [27.5, 4.5]}
  - {name: robot-b, start: [27.5, 4.5], goal: [2.5, 4.5]}
