# The largest world that validates (500 x 500 m), with long crossings: issue 11 item 1.
# Used by tests/test_cli_hardening.py and scripts/big_world_planning.py.
name: big500
world: {width: 500, height: 500}
obstacles:
- kind: box
  min: [100, 100]
  max: [110, 400]
- kind: box
  min: [200, 50]
  max: [210, 300]
- kind: box
  min: [300, 200]
  max: [310, 450]
- kind: box
  min: [400, 100]
  max: [410, 400]
- kind: circle
  center: [250, 400]
  radius: 10
robots:
- name: r1
  start: [20, 20]
  goal: [480, 480]
- name: r2
  start: [20, 480]
  goal: [480, 20]
- name: r3
  start: [250, 20]
  goal: [250, 480]
