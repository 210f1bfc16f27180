# Training throughput of deepmnavigate at the paper preset global map (250 cells over 500 m): 4 scenes x 20 robots, 128 steps, the paper's PPO settings.
network: deepmnavigate
map: {encoder: global-map, cells: 250, extent: 500}
seed: 1
threads: 1
checkpoint_every: 1000
envs: 4
horizon: 128
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 2, scenes: [{family: free, agents: 20}]}
