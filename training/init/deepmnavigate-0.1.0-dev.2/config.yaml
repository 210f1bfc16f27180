# Training recipe for DeepMNavigate: local-drl plus the map branch, started
# from the shipped local-drl (the paper's "pre-training": the new network is
# exactly the local-drl function at iteration 0), then the paper's two
# stages. Run it from the repository root (the init path is relative):
#   mnav train configs/train/deepmnavigate.yaml --out runs/deepmnavigate
# and resume with --resume.
#
# Map: robot-centred local map, 32 x 32 cells over 16 m (0.5 m cells), one
# channel. Why not the paper's 250 x 250 global map: its CNN trains at ~57
# agent-steps/s on this machine against ~250 for this one (BENCHMARKS.md,
# configs/bench/throughput-deepmnavigate-32.yaml), and an 8 m radius still
# holds the benchmark rooms' walls, doors and most goals; see
# docs/learning.md. The paper preset still loads and runs (`--param
# weights=...` with a model trained at that preset).
#
# Sized to ~430 agent-steps/s (two libtorch threads): ~7 000 agent-steps per iteration (two scenes
# of whole 32 s episodes), ~15 s per iteration, 360 iterations ~ 90 min.
network: deepmnavigate
init: models/local-drl/model.pt
map: {encoder: local-map, cells: 32, extent: 16}
seed: 2
threads: 2
checkpoint_every: 5
envs: 2
horizon: 320
laser: {beams: 512, frames: 3, range: 4.0}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
stages:
  # Stage 1: about 20 robots, random starts and goals, free space; the map
  # branch learns what the shared layers already know.
  - name: stage1
    iterations: 40
    scenes:
      - {family: free, agents: 20}
  # Stage 2: narrow passages, random obstacles and exchanges, where what lies
  # beyond the laser's 4 m matters.
  - name: stage2
    iterations: 160
    scenes:
      - {family: passage, agents: 10, weight: 2}
      - {family: random, agents: 20, weight: 2}
      - {family: swap, agents: 20}
      - {family: free, agents: 20}
  # Stage 3: walls with two gaps as well. Added at iteration 200 after the
  # stage-2 policy drove both groups of the corridor benchmark into the same
  # corridor (docs/learning.md).
  - name: stage3
    iterations: 160
    scenes:
      - {family: passages, agents: 10, weight: 2}
      - {family: passage, agents: 10}
      - {family: random, agents: 20, weight: 2}
      - {family: swap, agents: 20}
      - {family: free, agents: 20}
