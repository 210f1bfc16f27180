# A tiny run for CI: local-drl on small free-space scenes. First checkpoint
# within seconds, done within about a minute on a 2-core machine.
network: local-drl
seed: 7
threads: 1
checkpoint_every: 2
envs: 2
horizon: 64
laser: {beams: 512, frames: 3, range: 4.0}
ppo: {lr: 3.0e-4, epochs: 3, minibatch: 256, entropy: 0.001}
stages:
  - name: stage1
    iterations: 6
    scenes:
      - {family: free, agents: 4}
  - name: stage2
    iterations: 4
    scenes:
      - {family: free, agents: 4, weight: 1}
      - {family: passage, agents: 4, weight: 1}
