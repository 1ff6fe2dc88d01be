# 16 robots crossing a 60 x 60 m floor through its middle (issue 16's crowded case), four
# from each side, each to the mirrored point of the opposite side; four shelves block the
# middle lanes near the walls (lanes, not a circle: compare crossing-16).
name: crossing-lanes-16
description: "16 robots crossing a 60 x 60 m floor through its middle, four from each side"
world: {width: 60, height: 60, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: shelf-w, min: [8, 27], max: [10, 33], height: 2.0}
  - {kind: box, name: shelf-e, min: [50, 27], max: [52, 33], height: 2.0}
  - {kind: box, name: shelf-s, min: [27, 8], max: [33, 10], height: 2.0}
  - {kind: box, name: shelf-n, min: [27, 50], max: [33, 52], height: 2.0}
robots:
  - {name: west1, start: [3, 14], goal: [57, 46]}
  - {name: west2, start: [3, 22], goal: [57, 38]}
  - {name: west3, start: [3, 30], goal: [57, 30]}
  - {name: west4, start: [3, 38], goal: [57, 22]}
  - {name: east1, start: [57, 18], goal: [3, 42]}
  - {name: east2, start: [57, 26], goal: [3, 34]}
  - {name: east3, start: [57, 34], goal: [3, 26]}
  - {name: east4, start: [57, 42], goal: [3, 18]}
  - {name: south1, start: [14, 3], goal: [46, 57]}
  - {name: south2, start: [22, 3], goal: [38, 57]}
  - {name: south3, start: [30, 3], goal: [30, 57]}
  - {name: south4, start: [38, 3], goal: [22, 57]}
  - {name: north1, start: [18, 57], goal: [42, 3]}
  - {name: north2, start: [26, 57], goal: [34, 3]}
  - {name: north3, start: [34, 57], goal: [26, 3]}
  - {name: north4, start: [42, 57], goal: [18, 3]}
