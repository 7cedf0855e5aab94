# A walker crosses the room and stops on (or near) the robot's goal for 8 s, then walks on:
# where it stops varies with its speed (0.6-1.0 m/s) and start time. The robot should wait
# clear of them and reach the goal once they leave.
time_limit: 45.0
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  walls: true
  boxes:
    - {center: [5.0, 1.0], size: [1.0, 1.0]}
    - {center: [4.0, 4.8], size: [0.8, 0.6], yaw: 0.4}
robot:
  start: [1.0, 3.0, 0.0]
  goal: [8.5, 3.0]
pedestrians:
  - waypoints: [[8.5, 5.5], [8.6, 3.1], [9.0, 0.6]]
    speed: 0.8
    speed_jitter: 0.2
    start_time: 0.5
    start_time_jitter: 2.0
    radius: 0.25
    behavior: stop
    behavior_time: 3.0
    behavior_duration: 8.0
