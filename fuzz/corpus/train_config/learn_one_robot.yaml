# Statistical test: PPO must teach local-drl to drive one robot to its goal
# in free space (success from ~0 to >= 0.9 on 20 unseen scenes) within CI
# time. 64 beams instead of 512 keep it fast; the machinery is the same.
network: local-drl
seed: 3
threads: 1
checkpoint_every: 100
envs: 8
horizon: 128
laser: {beams: 64, frames: 3, range: 4.0}
ppo: {lr: 5.0e-4, epochs: 8, minibatch: 128, entropy: 0.0, init_log_std: -0.7}
stages:
  - name: stage1
    iterations: 60
    scenes:
      - {family: free, agents: 1}
