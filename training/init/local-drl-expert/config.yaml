# Training recipe for local-drl, 0.1.0-dev.3: guarded PPO from the
# 0.1.0-dev.2 local-drl (training/init/local-drl-0.1.0-dev.2/, its recipe and log
# beside it) on the training families only: no benchmark family and no
# tight-space test scene is trained on. The learned plugins' laser guard
# (guard: 0.25, docs/learning.md "Tight spaces") is part of the environment,
# and the reward has the proximity term (our departure from the paper's).
# 95 iterations (0.79 M agent-steps) on one core; the run continues in
# training/local-drl/ (resume is exact; this recipe cut at 95 reproduces the
# shipped weights). Run from the repository root:
#   mnav train configs/train/local-drl.yaml --out runs/local-drl
network: local-drl
init: training/init/local-drl-0.1.0-dev.2/model.pt
seed: 22
threads: 1
checkpoint_every: 5
envs: 2
horizon: 320
laser: {beams: 512, frames: 3, range: 4.0}

ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
reward: {proximity: -0.2, proximity_distance: 0.15}
guard: 0.25
stages:
  - name: guarded
    iterations: 95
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
