network: deepmnavigate
init: training/init/deepmnavigate-0.1.0-dev.2/model.pt
seed: 21
threads: 1
checkpoint_every: 5
envs: 2
horizon: 320
laser: {beams: 512, frames: 3, range: 4.0}
map: {encoder: local-map, cells: 32, extent: 16}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
reward: {proximity: -0.2, proximity_distance: 0.15}
guard: 0.25
stages:
  - name: guarded
    iterations: 1000
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10}
      - {family: hallway, agents: 12, weight: 2}
      - {family: junction, agents: 12}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
