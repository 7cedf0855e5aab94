# The paper's head-on case: robot and person start and end on one line, walking at each other.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [3.0, 1.5], size: [1.0, 0.6], yaw: 0.0}
  cylinders:
    - {center: [6.5, 6.5], radius: 0.3}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [8.5, 4.0]
pedestrians:
  - waypoints: [[9.5, 4.0], [0.5, 4.0]]
    speed: 1.0
    start_time: 0.5
    speed_jitter: 0.1
    start_time_jitter: 0.5
