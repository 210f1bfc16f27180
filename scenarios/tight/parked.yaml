name: tight-parked
description: >
  Test scene (never used for training). A corridor 8 m long and 1.2 m wide
  between two bays; one robot parks at once against the north wall in the
  middle (its goal is 0.3 m ahead) and stays there, leaving a lane 0.83 m
  wide beside it; two robots come from each end and must pass it and each
  other.
time_limit: 60
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  - {start: [-0.15, 0.35, 0.0], goal: [0.15, 0.35]}
  - {start: [-2.5, 0.0, 0.0], goal: [5.6, 0.5]}
  - {start: [-3.3, 0.0, 0.0], goal: [5.6, -0.5]}
  - {start: [2.5, 0.0, 3.14159], goal: [-5.6, -0.5]}
  - {start: [3.3, 0.0, 3.14159], goal: [-5.6, 0.5]}
obstacles:
  # bays x in [-6.5, -4] and [4, 6.5], |y| < 1.5; corridor x in [-4, 4], |y| < 0.6
  - [[-6.7, 1.5], [6.7, 1.5], [6.7, 1.7], [-6.7, 1.7]]
  - [[-6.7, -1.7], [6.7, -1.7], [6.7, -1.5], [-6.7, -1.5]]
  - [[-6.7, -1.5], [-6.5, -1.5], [-6.5, 1.5], [-6.7, 1.5]]
  - [[6.5, -1.5], [6.7, -1.5], [6.7, 1.5], [6.5, 1.5]]
  - [[-4.0, 0.6], [4.0, 0.6], [4.0, 1.5], [-4.0, 1.5]]
  - [[-4.0, -1.5], [4.0, -1.5], [4.0, -0.6], [-4.0, -0.6]]
