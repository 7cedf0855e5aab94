# Francis et al. 2023, leaving a room: the robot leaves the furnished room of
# social_entering_room through its 1.2 m door while a person comes in. Social-force people who
# see the robot.
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 12.0, 8.0]
  walls: true
  boxes:
    - {center: [6.0, 1.9], size: [0.2, 3.8]}
    - {center: [6.0, 6.5], size: [0.2, 3.0]}
    - {center: [9.5, 6.0], size: [1.6, 0.8]}
  cylinders:
    - {center: [8.5, 2.0], radius: 0.35}
robot:
  start: [10.5, 3.5, 3.1415927]
  goal: [1.5, 4.0]
pedestrians:
  - waypoints: [[1.0, 6.5], [5.0, 4.4], [7.0, 4.4], [10.5, 4.8]]
    speed: 1.0
    speed_jitter: 0.15
    start_time: 1.5
    start_time_jitter: 2.0
crowd_model: {kind: social_force, robot_visible: true}
