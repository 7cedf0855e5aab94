# Francis et al. 2023, entering a room: the robot enters a furnished room through a 1.2 m door
# while a person leaves it. Social-force people who see the robot.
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
  start: [1.5, 4.0, 0.0]
  goal: [10.5, 3.5]
pedestrians:
  - waypoints: [[10.5, 4.5], [7.0, 4.4], [5.0, 4.4], [1.0, 6.5]]
    speed: 1.0
    speed_jitter: 0.15
    start_time: 2.0
    start_time_jitter: 2.0
crowd_model: {kind: social_force, robot_visible: true}
