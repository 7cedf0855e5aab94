# CrowdNav's circle crossing (Chen et al. 2019, "Crowd-robot interaction"): five people drawn
# per seed on a circle of radius 4 m around the room's centre, each walking at 1 m/s to the
# opposite point, ORCA people who see the robot; the robot crosses the circle from (6, 2) to
# (6, 10). An open floor (no walls), 25 s limit, as in CrowdNav.
time_limit: 25.0
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
  walls: false
robot:
  start: [6.0, 2.0, 1.5707963]
  goal: [6.0, 10.0]
crowd_model: {kind: orca, robot_visible: true}
generator: {kind: circle_crossing, people: 5, radius: 4.0, speed: 1.0, person_radius: 0.3}
