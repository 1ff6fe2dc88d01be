# thesis-env1 (models/scenarios/thesis-env1.yaml) plus actors: the main aisle is the band y 41-60
# between the shelves, which robot1 and robot2 drive along.
name: thesis-env1-people
description: "Thesis environment 1 with two people crossing the main aisle and a forklift looping in it (issue 24)"
world: {width: 100, height: 100, walls: true, wall_thickness: 1.0}
obstacles:
  - {kind: box, name: shelf-1, min: [29, 60], max: [35, 81], height: 2.0}          # obs(20:40, 30:35)
  - {kind: box, name: shelf-2a, min: [59, 60], max: [65, 81], height: 2.0}         # obs(20:40, 60:65)
  - {kind: box, name: shelf-2b, min: [59, 20], max: [65, 41], height: 2.0}         # obs(60:80, 60:65)
  - {kind: box, name: shelf-2c, min: [59, 75], max: [75, 81], height: 2.0}         # obs(20:25, 60:75)
  - {kind: box, name: unloading-1, min: [94, 60], max: [100, 81], height: 1.2}     # obs(20:40, 95:end)
  - {kind: box, name: unloading-2, min: [94, 20], max: [100, 41], height: 1.2}     # obs(60:80, 95:end)
  - {kind: box, name: loading-a, min: [0, 25], max: [20, 36], height: 1.2}         # obs(65:75, 1:20)
  - {kind: box, name: loading-b, min: [19, 20], max: [25, 41], height: 1.2}        # obs(60:80, 20:25)
robots:                                                                            # Table 4.5
  - {name: robot1, start: [90, 50], goal: [10, 10]}
  - {name: robot2, start: [10, 50], goal: [90, 10]}
  - {name: robot3, start: [10, 90], goal: [90, 90]}
actors:
  - {name: alice, kind: person, behaviour: social-force, path: [[45, 43], [45, 58], [45, 43]], loop: true, pause_s: 1}
  - {name: bob, kind: person, path: [[72, 58], [72, 43]], loop: true, pause_s: 2}
  - {name: lift, kind: forklift, path: [[30, 47], [85, 47], [85, 54], [30, 54]], loop: true, pause_s: 3}
