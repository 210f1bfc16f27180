# local-drl (Long et al. 2018) trained to navigate alone: no laser guard,
# recovery or goal approach in the loop, so a collision ends the robot's
# episode with the paper's -15 (docs/learning.md, "The network alone"). The
# same recipe as training/deepmnavigate-alone/, for the local-only network:
# the two runs' stage-2 rewards are the paper's Fig. 6.
#
# Starts from the shipped local-drl (training/init/local-drl-expert/, a copy
# of models/local-drl/ at 0.2.0, kept fixed). The expert is that network
# with the safety additions on (the laser guard 0.25, the recovery, the goal
# approach), acting with its mean: it never collides, and its commands
# differ from the network's only where the guard braked or the recovery
# turned away, which the learner can read from its own laser.
#
#   imitate:  DAgger (Ross et al. 2011). The executed command is the expert's
#             with probability beta, 0.5 -> 0 over 10 iterations, then the
#             learner's own: the labelled states are those the learner
#             visits, near misses included.
#   ppo:      PPO on the paper's reward (collision terminal, -15) with the
#             imitation loss kept as a small regulariser (bc 0.05), the
#             guard off.
#   ppo-self-guard: the same PPO, the expert's labels replaced by the
#             learner's own command with its speed cut where the laser
#             guard (0.25) would brake (bc 1.0, the mean only): a label
#             the network can meet from its own laser, unlike the expert's
#             recovery (a stall timer). The ppo stage before it reached
#             a flat reward and is cut where it stood. Cut itself at 415
#             iterations (1 045 in all, 9.09 M agent-steps): the weights
#             shipped as models/local-drl-alone/.
#
# Training families only (no benchmark family, no scenarios/tight scene), the
# tight ones (hallway, junction, doorway, passages) weighted up; four scenes
# of 160 steps per iteration. Run from the repository root:
#   mnav train configs/train/local-drl-alone.yaml --out runs/local-drl-alone
network: local-drl
init: training/init/local-drl-expert/model.pt
seed: 122
threads: 1
checkpoint_every: 5
envs: 4
horizon: 160
laser: {beams: 512, frames: 3, range: 4.0}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
reward: {proximity: -0.2, proximity_distance: 0.15}
guard: 0
expert:
  policy: local-drl
  params: {weights: training/init/local-drl-expert/model.pt, stochastic: false, guide: none,
           torch_threads: 1}
stages:
  - name: imitate
    iterations: 20
    imitation: {beta: 0.5, beta_end: 0.0, anneal: 10}
    scenes: &mix
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
  - name: ppo
    iterations: 610
    lr: 5.0e-5
    bc: 0.05
    scenes: *mix
  - name: ppo-self-guard
    iterations: 415
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes: *mix
