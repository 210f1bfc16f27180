# Small deepmnavigate training iteration for profiling: 1 scene x 20 robots, 64 steps,
# compact global map (64 cells over 32 m, windowed).
network: deepmnavigate
map: {encoder: global-map, cells: 64, extent: 32}
seed: 1
threads: 1
checkpoint_every: 1000
envs: 1
horizon: 64
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 1, scenes: [{family: free, agents: 20}]}
