# Training throughput of deepmnavigate (paper preset local map, 250 cells over 250 m): 1 scene x 20 robots, 32 steps
# (640 agent-steps), the paper's PPO settings.
network: deepmnavigate
map: {encoder: local-map, cells: 250, extent: 250}
seed: 1
threads: 1
checkpoint_every: 1000
envs: 1
horizon: 32
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 1, scenes: [{family: free, agents: 20}]}
