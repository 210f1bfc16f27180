# The recipe of BENCHMARKS.md "Distributed" (mpirun -np 2 mnav train against one
# process): local-drl from the shipped weights, 4 environments, 4 iterations.
network: local-drl
init: models/local-drl/model.pt
seed: 3
threads: 1
checkpoint_every: 100
envs: 4
horizon: 128
laser: {beams: 512, frames: 3, range: 4.0}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
stages:
  - name: ppo
    iterations: 4
    scenes:
      - {family: swap, agents: 24}
      - {family: free, agents: 20}
