# The embedded default scenario of `mnav compare`: 16 robots swap places
# across a circle of radius 4 m around a 1 m square pillar.
name: default-crossing-16
dt: 0.1
time_limit: 60
goal_tolerance: 0.1
robot: {radius: 0.12, max_speed: 1.0, max_angular: 1.0, kinematics: differential}
policy: {type: straight}
agents:
  - {start: [4.0000, 0.0000, -3.1416], goal: [-4.0000, -0.0000]}
  - {start: [3.6955, 1.5307, -2.7489], goal: [-3.6955, -1.5307]}
  - {start: [2.8284, 2.8284, -2.3562], goal: [-2.8284, -2.8284]}
  - {start: [1.5307, 3.6955, -1.9635], goal: [-1.5307, -3.6955]}
  - {start: [0.0000, 4.0000, -1.5708], goal: [-0.0000, -4.0000]}
  - {start: [-1.5307, 3.6955, -1.1781], goal: [1.5307, -3.6955]}
  - {start: [-2.8284, 2.8284, -0.7854], goal: [2.8284, -2.8284]}
  - {start: [-3.6955, 1.5307, -0.3927], goal: [3.6955, -1.5307]}
  - {start: [-4.0000, 0.0000, -0.0000], goal: [4.0000, -0.0000]}
  - {start: [-3.6955, -1.5307, 0.3927], goal: [3.6955, 1.5307]}
  - {start: [-2.8284, -2.8284, 0.7854], goal: [2.8284, 2.8284]}
  - {start: [-1.5307, -3.6955, 1.1781], goal: [1.5307, 3.6955]}
  - {start: [-0.0000, -4.0000, 1.5708], goal: [0.0000, 4.0000]}
  - {start: [1.5307, -3.6955, 1.9635], goal: [-1.5307, 3.6955]}
  - {start: [2.8284, -2.8284, 2.3562], goal: [-2.8284, 2.8284]}
  - {start: [3.6955, -1.5307, 2.7489], goal: [-3.6955, 1.5307]}
obstacles:
  - [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
