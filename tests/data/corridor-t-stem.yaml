# Issue 23 item 13: T corridor: the stem (north, mid-way) is the only passing place; 1.5 m corridors.
# Made by a free-rectangle generator (obstacles = the rest inside the walls).
name: t-stem
description: 'T corridor: the stem (north, mid-way) is the only passing place'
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
