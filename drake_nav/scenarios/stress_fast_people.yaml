# Stress: three fast people (1.5 m/s) crossing and walking head-on.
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
  - {waypoints: [[9.5, 3.9], [0.5, 3.9]], speed: 1.5, start_time: 1.0, speed_jitter: 0.1, start_time_jitter: 1.0}
  - {waypoints: [[4.0, 0.5], [4.0, 7.5]], speed: 1.4, start_time: 2.0, speed_jitter: 0.1, start_time_jitter: 1.0}
  - {waypoints: [[7.5, 7.5], [7.5, 0.5]], speed: 1.5, start_time: 3.0, speed_jitter: 0.1, start_time_jitter: 1.0}
