# The paper's scene 1, reconstructed from its text ("the complexity of the task was increased from
# scene1 to scene4"); its figures are not available. Walls only. A person walks head-on along the
# robot's line (both starts and goals on one line), blind to the robot.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[9.5, 4.0], [0.5, 4.0]]
    speed: 1.0
    start_time: 1.0
    speed_jitter: 0.15
    start_time_jitter: 1.0
