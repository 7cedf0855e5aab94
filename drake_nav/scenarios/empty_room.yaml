# A walled 10 x 8 m room with nothing in it: the robot crosses it.
time_limit: 30.0
world:
  bounds: [0.0, 0.0, 10.0, 8.0]
  walls: true
robot:
  start: [1.0, 4.0, 0.0]
  goal: [9.0, 4.0]
