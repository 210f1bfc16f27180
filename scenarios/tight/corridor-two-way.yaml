name: tight-corridor-two-way
description: >
  Test scene (never used for training). A corridor 10 m long and 1.2 m wide
  between two bays 2 m deep and 3 m wide; three robots in single file enter
  from each end and meet head-on in the middle: two robots fit abreast
  (0.48 m of 1.2 m), so each pair must pass side by side.
time_limit: 60
collision_tolerance: 0
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  # left to right, in the corridor's left half
  - {start: [-2.6, 0.0, 0.0], goal: [6.3, 0.8]}
  - {start: [-3.4, 0.0, 0.0], goal: [6.3, 0.0]}
  - {start: [-4.2, 0.0, 0.0], goal: [6.3, -0.8]}
  # right to left
  - {start: [2.6, 0.0, 3.14159], goal: [-6.3, -0.8]}
  - {start: [3.4, 0.0, 3.14159], goal: [-6.3, 0.0]}
  - {start: [4.2, 0.0, 3.14159], goal: [-6.3, 0.8]}
obstacles:
  # outer walls of the two bays, 0.2 m thick
  - [[-7.2, 1.5], [7.2, 1.5], [7.2, 1.7], [-7.2, 1.7]]
  - [[-7.2, -1.7], [7.2, -1.7], [7.2, -1.5], [-7.2, -1.5]]
  - [[-7.2, -1.5], [-7.0, -1.5], [-7.0, 1.5], [-7.2, 1.5]]
  - [[7.0, -1.5], [7.2, -1.5], [7.2, 1.5], [7.0, 1.5]]
  # the corridor's sides: solid blocks x in [-5, 5] above and below it
  - [[-5.0, 0.6], [5.0, 0.6], [5.0, 1.5], [-5.0, 1.5]]
  - [[-5.0, -1.5], [5.0, -1.5], [5.0, -0.6], [-5.0, -0.6]]
