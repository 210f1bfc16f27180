name: tight-abreast
description: >
  Test scene (never used for training). Two pairs of robots, each pair side
  by side 0.6 m apart, drive from a bay into a corridor 6 m long and 1.1 m
  wide and on to a bay beyond: a pair fits abreast with 0.13 m to each wall
  and 0.36 m between the robots, or falls into single file.
time_limit: 45
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  - {start: [-1.5, 0.3, 0.0], goal: [7.8, 0.3]}
  - {start: [-1.5, -0.3, 0.0], goal: [7.8, -0.3]}
  - {start: [-2.5, 0.3, 0.0], goal: [7.0, 0.3]}
  - {start: [-2.5, -0.3, 0.0], goal: [7.0, -0.3]}
obstacles:
  # bays x in [-3, 0] and [6, 9], |y| < 1.5; corridor x in [0, 6], |y| < 0.55
  - [[-3.2, 1.5], [9.2, 1.5], [9.2, 1.7], [-3.2, 1.7]]
  - [[-3.2, -1.7], [9.2, -1.7], [9.2, -1.5], [-3.2, -1.5]]
  - [[-3.2, -1.5], [-3.0, -1.5], [-3.0, 1.5], [-3.2, 1.5]]
  - [[9.0, -1.5], [9.2, -1.5], [9.2, 1.5], [9.0, 1.5]]
  - [[0.0, 0.55], [6.0, 0.55], [6.0, 1.5], [0.0, 1.5]]
  - [[0.0, -1.5], [6.0, -1.5], [6.0, -0.55], [0.0, -0.55]]
