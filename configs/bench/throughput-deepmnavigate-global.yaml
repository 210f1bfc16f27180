# Training throughput of deepmnavigate (compact global map, 64 cells over 32 m, windowed): 4 scenes x 20 robots, 128 steps each
# (10 240 agent-steps per iteration), the paper's PPO settings.
network: deepmnavigate
map: {encoder: global-map, cells: 64, extent: 32}
seed: 1
threads: 1
checkpoint_every: 1000
envs: 4
horizon: 128
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 2, scenes: [{family: free, agents: 20}]}
