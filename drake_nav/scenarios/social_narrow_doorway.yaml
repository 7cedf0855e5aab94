# Francis et al. 2023, narrow doorway: a wall across the room with a 1.0 m doorway, too narrow
# for the robot and a person side by side; a person comes through it from the far side as the
# robot arrives. Social-force people who see the robot.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [5.0, 1.75], size: [0.2, 3.5]}
    - {center: [5.0, 6.25], size: [0.2, 3.5]}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[9.0, 4.3], [6.0, 4.0], [4.0, 4.0], [1.0, 4.3]]
    speed: 1.0
    speed_jitter: 0.15
    start_time: 0.5
    start_time_jitter: 2.0
crowd_model: {kind: social_force, robot_visible: true}
