# Issue 23 item 13: L corridor, 2.5 m bay on the vertical leg's inner (west) side near robot-b; 1.5 m corridors.
# Made by a free-rectangle generator (obstacles = the rest inside the walls).
name: l-bay-inner
description: L corridor, 2.5 m bay on the vertical leg's inner (west) side near robot-b
world:
  width: 30
  height: 20
  walls: true
  wall_thickness: 1.0
obstacles:
- kind: box
  min:
  - 1.0
  - 1.0
  max:
  - 29.0
  - 3.75
  height: 2.0
- kind: box
  min:
  - 20.25
  - 3.75
  max:
  - 29.0
  - 5.25
  height: 2.0
- kind: box
  min:
  - 1.0
  - 5.25
  max:
  - 18.75
  - 13
  height: 2.0
- kind: box
  min:
  - 20.25
  - 5.25
  max:
  - 29.0
  - 13
  height: 2.0
- kind: box
  min:
  - 1.0
  - 13
  max:
  - 16.25
  - 15.5
  height: 2.0
- kind: box
  min:
  - 20.25
  - 13
  max:
  - 29.0
  - 15.5
  height: 2.0
- kind: box
  min:
  - 1.0
  - 15.5
  max:
  - 18.75
  - 19.0
  height: 2.0
- kind: box
  min:
  - 20.25
  - 15.5
  max:
  - 29.0
  - 19.0
  height: 2.0
robots:
- name: robot-a
  start:
  - 2.5
  - 4.5
  goal:
  - 19.5
  - 17.5
- name: robot-b
  start:
  - 19.5
  - 17.5
  goal:
  - 2.5
  - 4.5
