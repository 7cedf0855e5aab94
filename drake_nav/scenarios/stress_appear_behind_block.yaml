# Stress: a person steps out from behind a block at close range as the robot passes.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [5.0, 5.2], size: [1.6, 1.6]}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[5.0, 6.3], [6.3, 6.3], [6.3, 0.5]]
    speed: 1.0
    start_time: 3.5
    speed_jitter: 0.2
    start_time_jitter: 1.5
