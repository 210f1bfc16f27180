# Training throughput of deepmnavigate (local map, 32 cells over 16 m): 4 scenes x 20 robots, 128 steps each
# (10 240 agent-steps per iteration), the paper's PPO settings.
network: deepmnavigate
map: {encoder: local-map, cells: 32, extent: 16}
seed: 1
threads: 1
checkpoint_every: 1000
envs: 4
horizon: 128
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 3, scenes: [{family: free, agents: 20}]}
