# Francis et al. 2023, blind corner: an L-shaped corridor 2.5 m wide; a person comes round the
# corner toward the robot, hidden by the block until both are near it. Social-force people who
# see the robot (once it is in their line of sight or not: the model has no occlusion).
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 10.0]
  walls: true
  boxes:
    - {center: [3.75, 6.25], size: [7.5, 7.5]}
robot:
  start: [1.0, 1.25, 0.0]
  goal: [8.75, 9.0]
pedestrians:
  - waypoints: [[8.75, 9.5], [8.75, 1.25], [0.5, 1.25]]
    speed: 1.0
    speed_jitter: 0.15
    start_time: 2.0
    start_time_jitter: 2.0
crowd_model: {kind: social_force, robot_visible: true}
