# The paper's scene 2, reconstructed from its text ("the complexity of the task was increased from
# scene1 to scene4"); its figures are not available. A room with blocks. A person crosses the
# robot's way mid-room.
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [3.0, 2.4], size: [1.2, 1.0], yaw: 0.2}
    - {center: [3.4, 6.0], size: [1.0, 1.2], yaw: -0.3}
    - {center: [7.0, 2.0], size: [1.0, 0.8], yaw: 0.0}
    - {center: [6.8, 5.8], size: [1.4, 0.8], yaw: 0.5}
  cylinders:
    - {center: [5.0, 1.2], radius: 0.35}
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
pedestrians:
  - waypoints: [[5.0, 7.4], [5.0, 0.6]]
    speed: 0.9
    start_time: 1.5
    speed_jitter: 0.15
    start_time_jitter: 1.0
