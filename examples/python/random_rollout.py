#!/usr/bin/env python3
"""Random robots: a parallel_env episode with actions sampled from each
robot's action space (docs/python.md).

    .venv/bin/python examples/python/random_rollout.py --agents 20
"""
import argparse

import mnav

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--family", default="circle")
ap.add_argument("--agents", type=int, default=20)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--steps", type=int, default=1000)
args = ap.parse_args()

env = mnav.parallel_env(family=args.family, agents=args.agents, seed=args.seed)
obs, infos = env.reset(seed=args.seed)
for a in env.possible_agents:
    env.action_space(a).seed(args.seed + int(a.split("_")[1]))
total = {a: 0.0 for a in env.possible_agents}
steps = 0
while env.agents and steps < args.steps:
    actions = {a: env.action_space(a).sample() for a in env.agents}
    obs, rewards, terminations, truncations, infos = env.step(actions)
    for a, r in rewards.items():
        total[a] += r
    steps += 1
m = mnav.compute_metrics(env.scene)
print(f"random: {steps} steps, success {m.success_rate:.3f}, collisions {m.collision_rate:.3f}, "
      f"mean return {sum(total.values()) / len(total):.2f}")
