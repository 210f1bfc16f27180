name: tight-queue
description: >
  Test scene (never used for training). Five robots follow each other from a
  bay through a corridor 8 m long and 1.0 m wide to a bay beyond; the leader
  drives at most 0.3 m/s, so the others catch up with it in the corridor and
  must queue behind it (or squeeze past: 1.0 m leaves 0.76 m beside it).
time_limit: 90
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  - {start: [-2.0, 0.0, 0.0], goal: [5.8, 0.0], max_speed: 0.3}
  - {start: [-3.0, 0.0, 0.0], goal: [5.8, 0.8]}
  - {start: [-4.0, 0.0, 0.0], goal: [5.8, -0.8]}
  - {start: [-5.0, 0.4, 0.0], goal: [6.5, 0.4]}
  - {start: [-5.6, -0.4, 0.0], goal: [6.5, -0.4]}
obstacles:
  # bays x in [-7, -4] and [4, 7], y in [-1.4, 1.4]; corridor x in [-4, 4], |y| < 0.5
  - [[-7.2, 1.4], [7.2, 1.4], [7.2, 1.6], [-7.2, 1.6]]
  - [[-7.2, -1.6], [7.2, -1.6], [7.2, -1.4], [-7.2, -1.4]]
  - [[-7.2, -1.4], [-7.0, -1.4], [-7.0, 1.4], [-7.2, 1.4]]
  - [[7.0, -1.4], [7.2, -1.4], [7.2, 1.4], [7.0, 1.4]]
  - [[-4.0, 0.5], [4.0, 0.5], [4.0, 1.4], [-4.0, 1.4]]
  - [[-4.0, -1.4], [4.0, -1.4], [4.0, -0.5], [-4.0, -0.5]]
