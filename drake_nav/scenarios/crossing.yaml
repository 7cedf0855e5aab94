# The paper's crossing case: a person walks across the robot's line and meets it mid-room.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [2.5, 6.5], size: [1.2, 0.8], yaw: 0.3}
    - {center: [7.5, 1.5], size: [0.8, 0.8], yaw: 0.0}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[5.0, 0.6], [5.0, 7.4]]
    speed: 0.8
    start_time: 1.0
    speed_jitter: 0.1
    start_time_jitter: 0.5
