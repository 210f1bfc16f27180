# Training throughput of local-drl: 4 scenes x 20 robots, 128 steps each
# (10 240 agent-steps per iteration), the paper's PPO settings.
network: local-drl
seed: 1
threads: 1
checkpoint_every: 1000
envs: 4
horizon: 128
ppo: {epochs: 4, minibatch: 1024}
stages:
  - {name: stage1, iterations: 3, scenes: [{family: free, agents: 20}]}
