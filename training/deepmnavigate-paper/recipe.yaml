# Training recipe for DeepMNavigate at the paper's map:
# the global motion-information map of Section IV-E, 250 x 250 cells over
# 500 m (2 m cells), one channel, world frame. Starts from the shipped
# local-drl (its laser branch and shared layers; the map branch starts
# fresh), as the paper starts from Long et al.'s policy. Guarded PPO on the
# training families only, as the shipped deepmnavigate (configs/train/
# deepmnavigate.yaml): no benchmark family and no tight-space test scene is
# trained on. The map branch runs on the exact sparse / windowed evaluation
# (docs/learning.md "Sparse map branch"). Run from the repository root:
#   mnav train configs/train/deepmnavigate-paper.yaml --out training/deepmnavigate-paper
network: deepmnavigate
init: models/local-drl/model.pt
seed: 31
threads: 1
checkpoint_every: 5
envs: 2
horizon: 320
laser: {beams: 512, frames: 3, range: 4.0}
map: {encoder: global-map, cells: 250, extent: 500}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
reward: {proximity: -0.2, proximity_distance: 0.15}
guard: 0.25
stages:
  - name: free
    iterations: 20
    scenes:
      - {family: free, agents: 20}
  - name: guarded
    iterations: 180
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
