# Stress: a person stands beside the robot's way for 4-6 s (long enough to be mapped), then walks across it.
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
  - waypoints: [[4.5, 4.8], [4.5, 1.0]]
    speed: 1.0
    start_time: 4.0
    speed_jitter: 0.2
    start_time_jitter: 2.0
