# Overtaking: a walker at 0.6 m/s ahead of the robot, off the corridor's centre line, walking
# its way down a 4 m wide corridor with a pillar, blind to it; the robot should pass them.
time_limit: 60.0
world:
  bounds: [0.0, 0.0, 20.0, 4.0]
  walls: true
  cylinders:
    - {center: [12.0, 3.3], radius: 0.25}
robot:
  start: [1.0, 2.0, 0.0]
  goal: [19.0, 2.0]
pedestrians:
  - waypoints: [[3.5, 1.7], [19.8, 2.2]]
    speed: 0.6
    speed_jitter: 0.15
    start_time_jitter: 1.0
