# Overtaking: a slow walker (0.4 m/s) ahead of the robot, walking its way down a 3 m wide
# corridor, blind to it. Wide enough to pass beside them (the robot's 0.35 m and a berth);
# trailing them the whole way takes about 45 s, passing about 25 s.
time_limit: 60.0
world:
  bounds: [0.0, 0.0, 20.0, 3.0]
  walls: true
robot:
  start: [1.0, 1.5, 0.0]
  goal: [19.0, 1.5]
pedestrians:
  - waypoints: [[3.0, 1.5], [19.8, 1.5]]
    speed: 0.4
    speed_jitter: 0.1
    start_time_jitter: 1.0
