# CrowdNav's square crossing (Chen et al. 2019): five people drawn per seed, each starting in
# one half of a 10 m square around the room's centre and walking at 1 m/s to a point in the
# other half; ORCA people who see the robot, which crosses from (6, 2) to (6, 10). An open
# floor (no walls), 25 s limit.
time_limit: 25.0
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
  walls: false
robot:
  start: [6.0, 2.0, 1.5707963]
  goal: [6.0, 10.0]
crowd_model: {kind: orca, robot_visible: true}
generator: {kind: square_crossing, people: 5, width: 10.0, speed: 1.0, person_radius: 0.3}
