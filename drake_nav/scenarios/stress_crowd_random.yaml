# Stress: ten people walking at random (start and goals drawn from the seed) in a cluttered room.
time_limit: 60.0
world:
  bounds: [0.0, 0.0, 12.0, 10.0]
  walls: true
  boxes:
    - {center: [4.0, 3.0], size: [1.0, 1.0]}
    - {center: [8.0, 7.0], size: [1.5, 0.8]}
    - {center: [3.0, 7.5], size: [0.8, 1.4]}
  cylinders:
    - {center: [6.0, 5.0], radius: 0.4}
    - {center: [9.0, 3.0], radius: 0.3}
robot:
  start: [1.0, 1.0, 0.6]
  goal: [11.0, 9.0]
pedestrians:
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
  - {behavior: random, speed: 1.0, speed_jitter: 0.4}
