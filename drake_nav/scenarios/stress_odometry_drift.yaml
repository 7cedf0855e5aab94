# Stress: odometry drifting 2% of the distance travelled and 1% of the angle turned; a person crosses.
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
  - waypoints: [[5.0, 7.5], [5.0, 0.5]]
    speed: 1.0
    start_time: 2.0
    speed_jitter: 0.2
    start_time_jitter: 1.0
faults:
  pose:
    position_drift: 0.02
    yaw_drift: 0.01
