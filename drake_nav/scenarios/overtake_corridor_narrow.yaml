# A walker at 0.5 m/s ahead of the robot in a corridor 1.4 m wide, too narrow to pass them
# (their 0.5 m and the robot's 0.35 m leave 0.55 m, less than two berths): the robot should
# trail them, keeping its distance, and never push past.
time_limit: 60.0
world:
  bounds: [0.0, 0.0, 16.0, 1.4]
  walls: true
robot:
  start: [1.0, 0.7, 0.0]
  goal: [15.0, 0.7]
pedestrians:
  - waypoints: [[3.0, 0.7], [15.8, 0.7]]
    speed: 0.5
    speed_jitter: 0.1
    start_time_jitter: 1.0
