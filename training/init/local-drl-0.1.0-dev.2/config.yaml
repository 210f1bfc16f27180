# Training recipe for local-drl (Long et al. 2018): the paper's two stages,
# then two that lengthen the episodes and add position exchanges.
# Sized from BENCHMARKS.md ("Learned policies"): ~800 agent-steps/s on this
# 2-core machine; stages 1-2 (10 000 agent-steps per iteration) take about
# 70 minutes, stages 3-4 (~7 000 per iteration) about 30; resume across
# sessions with --resume. Why stage 3 exists: after stage 2 the mean policy
# collided in every circle crossing (episodes of 128 steps never reach the
# crowded centre of a long crossing), see docs/learning.md.
network: local-drl
seed: 1
threads: 1
checkpoint_every: 5
envs: 4
horizon: 128
laser: {beams: 512, frames: 3, range: 4.0}
ppo: {lr: 3.0e-4, epochs: 4, minibatch: 1024, entropy: 0.001, init_log_std: -0.7}
stages:
  # Stage 1: about 20 robots, random starts and goals, free space.
  - name: stage1
    iterations: 250
    scenes:
      - {family: free, agents: 20}
  # Stage 2: mixed scenes with narrow passages and random obstacles.
  - name: stage2
    iterations: 50
    scenes:
      - {family: free, agents: 20}
      - {family: passage, agents: 10, weight: 2}
      - {family: random, agents: 20, weight: 2}
  # Stage 3: whole episodes (320 steps = 32 s) and crowded exchanges.
  - name: stage3
    iterations: 60
    envs: 2
    horizon: 320
    scenes:
      - {family: swap, agents: 20, weight: 2}
      - {family: swap, agents: 32}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: random, agents: 20}
  # Stage 4: a third of the learning rate, without the 32-robot exchanges
  # (collisions rose during stage 3 with them, docs/learning.md).
  - name: stage4
    iterations: 120
    envs: 2
    horizon: 320
    lr: 1.0e-4
    scenes:
      - {family: swap, agents: 20, weight: 2}
      - {family: free, agents: 20}
      - {family: passage, agents: 10}
      - {family: random, agents: 20}
