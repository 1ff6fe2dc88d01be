# Issue 23 item 13: T corridor with a 2.5 m bay south near robot-b; 1.5 m corridors.
# Made by a free-rectangle generator (obstacles = the rest inside the walls).
name: t-bay-south
description: T corridor with a 2.5 m bay south near robot-b
world:
  width: 30
  height: 14
  walls: true
  wall_thickness: 1.0
obstacles:
- kind: box
  min:
  - 1.0
  - 1.0
  max:
  - 21
  - 3.75
  height: 2.0
- kind: box
  min:
  - 23.5
  - 1.0
  max:
  - 29.0
  - 3.75
  height: 2.0
- kind: box
  min:
  - 1.0
  - 5.25
  max:
  - 14.25
  - 12
  height: 2.0
- kind: box
  min:
  - 15.75
  - 5.25
  max:
  - 29.0
  - 12
  height: 2.0
- kind: box
  min:
  - 1.0
  - 12
  max:
  - 29.0
  - 13.0
  height: 2.0
robots:
- name: robot-a
  start:
  - 2.5
  - 4.5
  goal:
  - 27.5
  - 4.5
- name: robot-b
  start:
  - 27.5
  - 4.5
  goal:
  - 2.5
  - 4.5
