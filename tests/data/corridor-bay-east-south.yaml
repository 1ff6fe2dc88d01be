# Issue 23 item 13: corridor-bay with the bay near robot-b (x 18.5-21), north / south of a 1.5 m corridor;
# the yielder (robot-b) reverses into it. Made by a free-rectangle generator (walls = the rest).
name: corridor-bay-east-south
obstacles:
- height: 2.0
  kind: box
  max: [29.0, 1.5]
  min: [1.0, 1.0]
- height: 2.0
  kind: box
  max: [18.5, 3.75]
  min: [1.0, 1.5]
- height: 2.0
  kind: box
  max: [29.0, 3.75]
  min: [21, 1.5]
- height: 2.0
  kind: box
  max: [29.0, 8.0]
  min: [1.0, 5.25]
robots:
- goal: [27.5, 4.5]
  name: robot-a
  start: [2.5, 4.5]
- goal: [2.5, 4.5]
  name: robot-b
  start: [27.5, 4.5]
world: {height: 9, wall_thickness: 1.0, walls: true, width: 30}
