# Stress: the lidar drops out three times (0.5, 1.0 and 0.5 s) while a person walks head-on.
time_limit: 40.0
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
  lidar:
    drop_windows: [[2.0, 2.5], [4.0, 5.0], [6.5, 7.0]]
