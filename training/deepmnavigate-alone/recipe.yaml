# DeepMNavigate trained to navigate alone: no laser guard, guide, recovery or
# goal approach in the loop, so a collision ends the robot's episode with the
# paper's -15 (docs/learning.md, "The network alone").
#
# Starts from the shipped deepmnavigate. The expert is the shipped network
# with the safety additions on (the laser guard 0.25, the recovery, the goal
# approach) but not the guide, acting with its mean: it drives where the
# network drives and never collides, so its commands say where to brake and
# when to turn away, which the learner can read from its own laser. (With
# the guide on too, the expert's turns towards the roadmap's path could not
# be told from the learner's inputs, and 40 iterations of that made the
# network worse: docs/learning.md, "Training changes".)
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
#             a flat reward and is cut where it stood.
#   ppo-self-guard-crowd: the same, with exchanges of 60 robots added to
#             the mix (a ring of about 10 m): the crowd crossings the
#             network came to collide in while the tight scenes improved.
#             Cut after 20 iterations for the next stage.
#   ppo-self-guard-groups: the same, with packed groups crossing (robots
#             0.5-0.8 m apart, denser than any other family) in place of
#             half the 60-robot exchanges: in the circles the network
#             collided with its neighbours abreast as the ring closed in.
#             Cut after 112 iterations.
#   ppo-self-guard-passages: the same, with two-gap walls crossed by 16
#             and 20 robots added (the corridor fell while the crowds
#             were trained). Cut after 24 iterations.
#   ppo-light-guard: the same with the guard's labels weighted 0.3, not
#             1.0: robots facing a wall toward a goal behind it stood
#             still or crept along it at 0.02-0.06 m/s, the command the
#             guard's labels ask for there. Cut after 42 iterations:
#             more robots collided (corridor collisions 0.24-0.53 over
#             1 160-1 180, 0.44-0.65 at 1 200).
#   ppo-self-guard-bottleneck: from 1 186, the guard's labels at 1.0 again,
#             with two formations meeting at a wall of 1-3 gaps added
#             (`bottleneck`): the network alone stood or collided where
#             whole groups met at gaps, which `passages` (robots from
#             random places) rarely shows.
#
# Training families only (no benchmark family, no scenarios/tight scene), the
# tight ones (hallway, junction, doorway, passages) weighted up; four scenes
# of 160 steps per iteration. Run from the repository root:
#   mnav train training/deepmnavigate-alone/recipe.yaml --out training/deepmnavigate-alone --resume
network: deepmnavigate
init: training/init/deepmnavigate-expert/model.pt
seed: 112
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
    iterations: 692
    lr: 5.0e-5
    bc: 0.05
    scenes: *mix
  - name: ppo-self-guard
    iterations: 276
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes: *mix
  - name: ppo-self-guard-crowd
    iterations: 20
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: swap, agents: 60, weight: 2}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
  - name: ppo-self-guard-groups
    iterations: 112
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: swap, agents: 60}
      - {family: groups, agents: 30, weight: 2}
      - {family: groups, agents: 50}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
  - name: ppo-self-guard-passages
    iterations: 24
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: swap, agents: 60}
      - {family: groups, agents: 30, weight: 2}
      - {family: groups, agents: 50}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: passages, agents: 16}
      - {family: passages, agents: 20}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
  - name: ppo-light-guard
    iterations: 42
    lr: 5.0e-5
    bc: 0.3
    self_guard: 0.25
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: swap, agents: 60}
      - {family: groups, agents: 30, weight: 2}
      - {family: groups, agents: 50}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: passages, agents: 16}
      - {family: passages, agents: 20}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
  - name: ppo-self-guard-bottleneck
    iterations: 2000
    lr: 5.0e-5
    bc: 1.0
    self_guard: 0.25
    scenes:
      - {family: swap, agents: 24, weight: 2}
      - {family: swap, agents: 40}
      - {family: swap, agents: 60}
      - {family: groups, agents: 30, weight: 2}
      - {family: groups, agents: 50}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: passages, agents: 10, weight: 2}
      - {family: passages, agents: 16}
      - {family: passages, agents: 20}
      - {family: hallway, agents: 12, weight: 3}
      - {family: junction, agents: 12, weight: 2}
      - {family: doorway, agents: 12, weight: 2}
      - {family: clutter, agents: 20, weight: 2}
      - {family: bottleneck, agents: 12, weight: 2}
      - {family: bottleneck, agents: 20, weight: 2}
      - {family: bottleneck, agents: 30}
