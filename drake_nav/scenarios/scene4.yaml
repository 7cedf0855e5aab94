# The paper's scene 4, reconstructed from its text ("the complexity of the task was increased from
# scene1 to scene4"); its figures are not available. A cluttered, maze-like room; a person crosses
# the robot's way.
time_limit: 60.0
world:
  bounds: [0.0, 0.0, 12.0, 10.0]
  walls: true
  boxes:
    - {center: [2.6, 3.0], size: [2.6, 0.3]}
    - {center: [3.8, 7.0], size: [0.3, 3.0]}
    - {center: [6.0, 4.6], size: [0.3, 3.4]}
    - {center: [8.2, 2.4], size: [2.4, 0.3]}
    - {center: [8.4, 7.2], size: [0.3, 2.6]}
    - {center: [10.2, 5.0], size: [1.2, 0.3]}
    - {center: [1.6, 8.2], size: [0.8, 0.8], yaw: 0.4}
    - {center: [6.0, 8.8], size: [1.0, 0.6]}
  cylinders:
    - {center: [4.6, 1.2], radius: 0.3}
    - {center: [9.6, 8.6], radius: 0.35}
robot:
  start: [1.0, 1.2, 0.0]
  goal: [11.0, 8.8]
pedestrians:
  - waypoints: [[10.8, 4.0], [7.2, 4.0], [7.2, 8.6], [1.2, 8.6]]
    speed: 0.9
    start_time: 3.0
    speed_jitter: 0.15
    start_time_jitter: 1.0
