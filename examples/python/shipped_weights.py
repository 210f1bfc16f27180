#!/usr/bin/env python3
"""The shipped local-drl network in PyTorch: its actions on parallel_env
observations equal the C++ plugin's (mean action, guard and recovery off).

    .venv/bin/python examples/python/shipped_weights.py
"""
import argparse
from typing import Any

import numpy as np
import torch

import mnav
from mnav.nets import LocalDrl, command, raw_vector

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--family", default="circle")
ap.add_argument("--agents", type=int, default=20)
ap.add_argument("--steps", type=int, default=40)
ap.add_argument("--weights", default=None, help="model.pt (default: the shipped local-drl)")
args = ap.parse_args()

torch.set_num_threads(1)
net, norm = LocalDrl.load(args.weights)
env = mnav.parallel_env(family=args.family, agents=args.agents, seed=0)
_: Any  # the throwaway name holds values of several types
obs, _ = env.reset(seed=0)
plugin = dict(stochastic=False, guard=0, recovery_after=0, goal_approach=0)  # the network's mean, nothing around it
if args.weights:
    plugin["weights"] = args.weights
worst = 0.0
for step in range(args.steps):
    if not env.agents:
        break
    cpp = env.expert_actions("local-drl", **plugin)
    vec = norm(np.stack([raw_vector(obs[a]) for a in env.agents]))
    with torch.no_grad():
        mean = net.mean(torch.from_numpy(vec)).numpy()
    for k, a in enumerate(env.agents):
        p = env.scene.params(int(a.split("_")[1]))
        ours = command(mean[k], p.max_speed, p.max_angular)
        worst = max(worst, float(np.abs(ours - cpp[a]).max()))
    obs, *_ = env.step(cpp)
print(f"largest difference between the PyTorch and the C++ local-drl actions over {step + 1} steps: {worst:.3g}")
if worst > 1e-5:
    raise SystemExit("local-drl in PyTorch does not reproduce the plugin")
