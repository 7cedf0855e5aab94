# The paper's scene 3, reconstructed from its text ("the complexity of the task was increased from
# scene1 to scene4"); its figures are not available. A wall across the room with one gap; the
# person comes through the gap toward the robot (head-on in the gap).
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
  boxes:
    - {center: [5.0, 1.6], size: [0.3, 3.2]}    # the wall from y = 0 to 3.2
    - {center: [5.0, 6.2], size: [0.3, 3.6]}    # and from y = 4.4 to 8: the gap is 1.2 m
    - {center: [2.5, 6.2], size: [1.0, 1.0], yaw: 0.4}
    - {center: [7.8, 1.8], size: [1.2, 0.8]}
robot:
  start: [1.0, 2.0, 0.0]
  goal: [9.0, 6.0]
pedestrians:
  - waypoints: [[8.5, 3.8], [5.0, 3.8], [1.5, 3.8]]
    speed: 0.9
    start_time: 2.0
    speed_jitter: 0.15
    start_time_jitter: 1.0
