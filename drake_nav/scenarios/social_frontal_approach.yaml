# Francis et al. 2023 ("Principles and guidelines for evaluating social robot navigation
# algorithms"), frontal approach: a person walks head-on at the robot down a 3 m wide corridor.
# Social-force people who see the robot.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 14.0, 3.0]
  walls: true
robot:
  start: [1.0, 1.5, 0.0]
  goal: [13.0, 1.5]
pedestrians:
  - waypoints: [[13.5, 1.5], [0.5, 1.5]]
    speed: 1.0
    speed_jitter: 0.15
    start_time_jitter: 1.0
crowd_model: {kind: social_force, robot_visible: true}
