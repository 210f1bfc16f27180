# Training recipe for local-drl (Long et al. 2018), two stages as in the
# paper's curriculum. Sized from BENCHMARKS.md ("Learned policies"): about
# 10 000 agent-steps per iteration at ~800 agent-steps/s on this 2-core
# machine, so stage 1 takes about an hour and stage 2 about another; resume
# across sessions with --resume.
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
    iterations: 250
    scenes:
      - {family: free, agents: 20}
      - {family: passage, agents: 10, weight: 2}
      - {family: random, agents: 20, weight: 2}
