# The antipodal circle: 8 robots on a circle of radius 8 m, each going to the opposite
# point, so every path crosses the centre and each goal is another robot's start.
name: circle-8
description: "Antipodal circle: 8 robots on a 16 m circle swap to the opposite points"
world: {width: 24, height: 24, walls: true, wall_thickness: 1.0}
obstacles: []
robots:
  - {name: robot1, start: [20.0000, 12.0000], goal: [4.0000, 12.0000]}
  - {name: robot2, start: [17.6569, 17.6569], goal: [6.3431, 6.3431]}
  - {name: robot3, start: [12.0000, 20.0000], goal: [12.0000, 4.0000]}
  - {name: robot4, start: [6.3431, 17.6569], goal: [17.6569, 6.3431]}
  - {name: robot5, start: [4.0000, 12.0000], goal: [20.0000, 12.0000]}
  - {name: robot6, start: [6.3431, 6.3431], goal: [17.6569, 17.6569]}
  - {name: robot7, start: [12.0000, 4.0000], goal: [12.0000, 20.0000]}
  - {name: robot8, start: [17.6569, 6.3431], goal: [6.3431, 17.6569]}
