# DeepMNavigate alone, second run: DAgger that weighs the states where the
# expert's additions step in. Continues from the first network-alone run
# (training/deepmnavigate-alone/, whose PPO stalled after iteration 172:
# docs/learning.md, "Training changes").
#
# The expert is the shipped network with the safety additions on (the laser
# guard 0.25, the recovery, the goal approach) but not the guide, acting with
# its mean. Where it brakes or turns away, its command differs from the
# learner's; those states are rare, and in a plain imitation loss they weigh
# as little as the open-road ones where the two agree. `emphasis: 4` counts a
# sample 1 + 4 * min(1, |expert - learner| / 0.25): up to 5 times.
#
#   imitate:  DAgger, the learner's own command executed from the start
#             (beta 0.3 -> 0 over 10 iterations), 40 iterations.
#   ppo:      PPO on the paper's reward (collision terminal, -15), the guard
#             off, with the weighted imitation loss as a regulariser (bc 0.2).
#
# Stopped at iteration 76 (0.54 M agent-steps): alone it did worse than the
# network it started from (docs/learning.md, "Training changes"), so its
# checkpoint is not kept; the log is. Its init, the first run's iteration
# 298, is no longer in the tree either (the first run went on and keeps
# only its latest checkpoint): git history holds it, at the commit that
# added this recipe.
#
# Training families only (no benchmark family, no scenarios/tight scene).
# Run from the repository root:
#   mnav train training/deepmnavigate-dagger/recipe.yaml --out training/deepmnavigate-dagger --resume
network: deepmnavigate
init: training/deepmnavigate-alone/checkpoints/ckpt-0000298/model.pt
seed: 113
threads: 1
checkpoint_every: 2
envs: 4
horizon: 160
laser: {beams: 512, frames: 3, range: 4.0}
map: {encoder: local-map, cells: 32, extent: 16}
ppo: {lr: 1.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001}
reward: {proximity: -0.2, proximity_distance: 0.15}
guard: 0
expert:
  policy: deepmnavigate
  params: {weights: training/init/deepmnavigate-expert/model.pt, stochastic: false, guide: none,
           torch_threads: 1}
stages:
  - name: imitate
    iterations: 40
    imitation: {beta: 0.3, beta_end: 0.0, anneal: 10}
    emphasis: 4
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
    iterations: 2000
    lr: 5.0e-5
    bc: 0.2
    emphasis: 4
    scenes: *mix
