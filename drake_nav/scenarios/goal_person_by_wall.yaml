# The goal lies 0.6 m from a wall at the end of a 2.4 m wide bay; a walker comes along the
# wall, stands on the goal for 6 s and walks back out of the bay past the robot's way.
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 12.0, 6.0]
  walls: true
  boxes:
    - {center: [8.5, 1.4], size: [5.0, 0.2]}
    - {center: [8.5, 4.2], size: [5.0, 0.2]}
robot:
  start: [1.0, 2.8, 0.0]
  goal: [11.4, 2.8]
pedestrians:
  - waypoints: [[6.5, 3.6], [11.3, 3.0], [6.5, 3.6], [1.0, 5.2]]
    speed: 0.9
    speed_jitter: 0.2
    start_time_jitter: 1.5
    radius: 0.25
    behavior: stop
    behavior_time: 5.4
    behavior_duration: 6.0
