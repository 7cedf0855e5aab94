# Stress: a box blocks the straight way at 3 s, after the first plan; a person crosses later.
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
  - waypoints: [[8.0, 7.5], [8.0, 0.5]]
    speed: 0.8
    start_time: 5.0
    speed_jitter: 0.2
    start_time_jitter: 2.0
faults:
  appearing_boxes:
    - {time: 3.0, center: [5.2, 4.0], size: [0.6, 2.4]}
