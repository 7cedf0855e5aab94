# CrowdNav's circle crossing (Chen et al. 2019) in its invisible setting: the five ORCA people
# drawn per seed on the 4 m circle do not see the robot (it must avoid them alone). Otherwise
# as circle_crossing: 1 m/s to the opposite point, the robot from (6, 2) to (6, 10), an open
# floor, 25 s limit.
time_limit: 25.0
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
  walls: false
robot:
  start: [6.0, 2.0, 1.5707963]
  goal: [6.0, 10.0]
crowd_model: {kind: orca, robot_visible: false}
generator: {kind: circle_crossing, people: 5, radius: 4.0, speed: 1.0, person_radius: 0.3}
