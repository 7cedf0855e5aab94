# Francis et al. 2023, overtaking: a slow person (0.5 m/s) walks ahead of the robot, the same
# way, down a 3 m wide corridor; the robot should pass them. Social-force people who see it.
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 16.0, 3.0]
  walls: true
robot:
  start: [1.0, 1.5, 0.0]
  goal: [15.0, 1.5]
pedestrians:
  - waypoints: [[3.0, 1.5], [15.5, 1.5]]
    speed: 0.5
    speed_jitter: 0.1
crowd_model: {kind: social_force, robot_visible: true}
