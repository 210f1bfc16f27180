policy: {type: orca, params: {time_horizon: 5}}
robot: {radius: 0.12, max_speed: 1.0, kinematics: differential}
dt: 0.1
time_limit: 30
seed: 4
obstacles:
  - [[3, -1], [4, -1], [4, 1], [3, 1]]
agents:
  - {start: [0, 0, 0], goal: [6, 0], policy: {type: straight}}
