#!/usr/bin/env python3
"""An NH-ORCA expert drives every robot of a parallel_env (the privileged
expert of imitation learning): the same episode `mnav run --policy nh-orca`
runs, step for step.

    .venv/bin/python examples/python/expert_rollout.py --family room --agents 10
"""
import argparse

import mnav

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--family", default="room")
ap.add_argument("--agents", type=int, default=10)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--expert", default="nh-orca")
args = ap.parse_args()

env = mnav.parallel_env(family=args.family, agents=args.agents, seed=args.seed)
obs, infos = env.reset(seed=args.seed)
returns = {a: 0.0 for a in env.possible_agents}
labels = 0
while env.agents:
    actions = env.expert_actions(args.expert)  # {robot: (v, w)}: (observation, label) pairs for imitation
    labels += len(actions)
    obs, rewards, terminations, truncations, infos = env.step(actions)
    for a, r in rewards.items():
        returns[a] += r
ours = mnav.compute_metrics(env.scene)
ref = mnav.run_episode(mnav.generate_scenario(args.family, args.agents, args.seed), policy=args.expert)
print(f"{args.expert} expert: {env.scene.steps} steps, {labels} labelled observations, "
      f"success {ours.success_rate:.3f}, extra time {ours.extra_time:.2f} s, "
      f"mean return {sum(returns.values()) / len(returns):.2f}")
print("same as mnav.run_episode:", ours.to_dict() == ref.to_dict())
