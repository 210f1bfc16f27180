name: tight-junction
description: >
  Test scene (never used for training). A T-junction: a corridor 10 m long
  and 1.2 m wide (west-east) with a branch 1.2 m wide and 4.4 m long going
  north from its middle, all ends closed. Two robots go west -> north, two
  east -> west, two north -> east: the flows cross and merge at the junction.
time_limit: 60
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: straight
agents:
  # west arm -> north arm
  - {start: [-3.0, 0.0, 0.0], goal: [-0.25, 4.4]}
  - {start: [-4.2, 0.0, 0.0], goal: [0.25, 3.6]}
  # east arm -> west arm
  - {start: [3.0, 0.0, 3.14159], goal: [-4.4, -0.25]}
  - {start: [4.2, 0.0, 3.14159], goal: [-3.6, 0.25]}
  # north arm -> east arm
  - {start: [0.0, 2.4, -1.5708], goal: [4.4, 0.25]}
  - {start: [0.0, 3.2, -1.5708], goal: [3.6, -0.25]}
obstacles:
  # main corridor x in [-5, 5], |y| < 0.6; branch |x| < 0.6, y in [0.6, 5]
  - [[-5.2, -0.8], [5.2, -0.8], [5.2, -0.6], [-5.2, -0.6]]   # south wall
  - [[-5.2, -0.6], [-5.0, -0.6], [-5.0, 0.6], [-5.2, 0.6]]   # west end
  - [[5.0, -0.6], [5.2, -0.6], [5.2, 0.6], [5.0, 0.6]]       # east end
  - [[-5.2, 0.6], [-0.6, 0.6], [-0.6, 0.8], [-5.2, 0.8]]     # north wall, west part
  - [[0.6, 0.6], [5.2, 0.6], [5.2, 0.8], [0.6, 0.8]]         # north wall, east part
  - [[-0.8, 0.8], [-0.6, 0.8], [-0.6, 5.0], [-0.8, 5.0]]     # branch, west side
  - [[0.6, 0.8], [0.8, 0.8], [0.8, 5.0], [0.6, 5.0]]         # branch, east side
  - [[-0.8, 5.0], [0.8, 5.0], [0.8, 5.2], [-0.8, 5.2]]       # branch end
