# Stress: the goal moves from (9, 4) to (8.5, 1.0) at 5 s; a person walks head-on.
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [3.5, 6.0], size: [1.2, 0.8]}
    - {center: [6.5, 2.0], size: [0.8, 1.2]}
  cylinders:
    - {center: [5.0, 5.6], radius: 0.3}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[9.5, 4.1], [0.5, 4.1]]
    speed: 1.0
    start_time: 1.0
    speed_jitter: 0.2
    start_time_jitter: 1.0
faults:
  goal_changes:
    - {time: 5.0, goal: [8.5, 1.0]}
