# A walker comes to stand for good 0.5-0.8 m beyond the robot's goal (its last waypoint,
# jittered along its way by its start time); a pose within the goal tolerance clear of them
# exists, and the robot should take it.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 7.0]
  walls: true
  boxes:
    - {center: [4.5, 2.0], size: [1.2, 0.8]}
  cylinders:
    - {center: [6.0, 5.0], radius: 0.3}
robot:
  start: [1.0, 3.5, 0.0]
  goal: [8.0, 3.5]
pedestrians:
  - waypoints: [[9.5, 6.5], [8.65, 3.55]]
    speed: 0.7
    speed_jitter: 0.2
    start_time: 1.0
    start_time_jitter: 3.0
    radius: 0.25
