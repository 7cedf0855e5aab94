# Francis et al. 2023, intersection: two 3 m wide corridors cross; a person comes down the
# crossing corridor, timed to meet the robot at the crossing. Social-force people who see it.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
  walls: true
  boxes:
    - {center: [2.25, 2.25], size: [4.5, 4.5]}
    - {center: [9.75, 2.25], size: [4.5, 4.5]}
    - {center: [2.25, 9.75], size: [4.5, 4.5]}
    - {center: [9.75, 9.75], size: [4.5, 4.5]}
robot:
  start: [1.0, 6.0, 0.0]
  goal: [11.0, 6.0]
pedestrians:
  - waypoints: [[6.0, 11.5], [6.0, 0.5]]
    speed: 1.0
    speed_jitter: 0.15
    start_time: 1.0
    start_time_jitter: 2.0
crowd_model: {kind: social_force, robot_visible: true}
