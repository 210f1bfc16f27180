name: tight-door
description: >
  Test scene (never used for training). Two rooms 3.65 m x 3.6 m joined by
  one door 0.8 m wide in a dividing wall 0.3 m thick; three robots cross
  each way, so the flows meet in the door.
time_limit: 60
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  - {start: [-2.4, -0.9, 0.0], goal: [2.6, 0.9]}
  - {start: [-2.4, 0.0, 0.0], goal: [2.6, 0.0]}
  - {start: [-2.4, 0.9, 0.0], goal: [2.6, -0.9]}
  - {start: [2.4, 0.9, 3.14159], goal: [-2.6, -0.9]}
  - {start: [2.4, 0.0, 3.14159], goal: [-2.6, 0.0]}
  - {start: [2.4, -0.9, 3.14159], goal: [-2.6, 0.9]}
obstacles:
  # rooms x in [-3.8, -0.15] and [0.15, 3.8], |y| < 1.8; outer walls 0.2 m
  - [[-4.0, 1.8], [4.0, 1.8], [4.0, 2.0], [-4.0, 2.0]]
  - [[-4.0, -2.0], [4.0, -2.0], [4.0, -1.8], [-4.0, -1.8]]
  - [[-4.0, -1.8], [-3.8, -1.8], [-3.8, 1.8], [-4.0, 1.8]]
  - [[3.8, -1.8], [4.0, -1.8], [4.0, 1.8], [3.8, 1.8]]
  # dividing wall with the door at |y| < 0.4
  - [[-0.15, 0.4], [0.15, 0.4], [0.15, 1.8], [-0.15, 1.8]]
  - [[-0.15, -1.8], [0.15, -1.8], [0.15, -0.4], [-0.15, -0.4]]
