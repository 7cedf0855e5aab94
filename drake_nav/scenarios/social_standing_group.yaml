# Francis et al. 2023, standing group: three people stand talking in a circle across the
# robot's straight way in a hall; the robot should go round the group, not through it. They
# stand where they are (social force: they step aside only if the robot comes close).
time_limit: 40.0
world:
  bounds: [0.0, 0.0, 12.0, 8.0]
  walls: true
robot:
  start: [1.0, 4.0, 0.0]
  goal: [11.0, 4.0]
pedestrians:
  - {waypoints: [[6.6, 4.0]], speed: 1.0, sway: 0.0}
  - {waypoints: [[5.7, 4.52]], speed: 1.0, sway: 0.0}
  - {waypoints: [[5.7, 3.48]], speed: 1.0, sway: 0.0}
crowd_model: {kind: social_force, robot_visible: true}
