#!/usr/bin/env python3
"""PPO in PyTorch on mnav.parallel_env: trains the local-drl network (Long
et al. 2018) with the paper's reward. A compact, readable loop -- the C++
trainer (`mnav train`) is the one that made the shipped models.

    .venv/bin/python examples/python/ppo_local_drl.py --iterations 50 --out /tmp/ppo

Start from the shipped weights with --init shipped (fine-tuning).
"""
import argparse
import csv
import os
from typing import Any, Dict, List, Optional

import numpy as np
import torch

import mnav
from mnav.nets import LocalDrl, Normalizer, command, raw_vector

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--family", default="circle")
ap.add_argument("--agents", type=int, default=6)
ap.add_argument("--iterations", type=int, default=20)
ap.add_argument("--horizon", type=int, default=128, help="steps per iteration")
ap.add_argument("--epochs", type=int, default=4)
ap.add_argument("--minibatch", type=int, default=256)
ap.add_argument("--lr", type=float, default=3e-4)
ap.add_argument("--gamma", type=float, default=0.99)
ap.add_argument("--lam", type=float, default=0.95)
ap.add_argument("--clip", type=float, default=0.2)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--init", choices=["random", "shipped"], default="random")
ap.add_argument("--out", default=None, help="directory for log.csv and model.pth")
args = ap.parse_args()

torch.manual_seed(args.seed)
torch.set_num_threads(1)
rng = np.random.default_rng(args.seed)
env = mnav.parallel_env(family=args.family, agents=args.agents, seed=args.seed)
e = env.environment
norm: Optional[Normalizer]
if args.init == "shipped":
    net, norm = LocalDrl.load()
else:
    net = LocalDrl(3, 512)
    norm = None
opt = torch.optim.Adam(net.parameters(), lr=args.lr)
vec_size = 3 * 512 + 4


class RunningNorm:
    """Running mean and variance per feature (as the C++ trainer's)."""

    def __init__(self, n):
        self.mean, self.var, self.count = np.zeros(n), np.ones(n), 0.0

    def update(self, x):
        m, v, c = x.mean(0), x.var(0), len(x)
        tot = self.count + c
        d = m - self.mean
        self.mean = self.mean + d * c / tot
        self.var = (self.var * self.count + v * c + d ** 2 * self.count * c / tot) / tot
        self.count = tot

    def normalizer(self):
        return Normalizer(self.mean, self.var)


stats = RunningNorm(vec_size)
if norm is not None:
    stats.mean, stats.var, stats.count = norm.mean.astype(np.float64), 1.0 / norm.inv_std.astype(np.float64) ** 2, 1e6
_: Any  # the throwaway name holds values of several types
obs, _ = env.reset(seed=args.seed)
log = []
for it in range(args.iterations):
    normalize = stats.normalizer()
    # ---- collect: one sequence of (vec, action, logp, value, reward, done) per robot and episode
    seqs: List[Dict[str, Any]]
    open_seq: Dict[str, int]
    raws: List[np.ndarray]
    seqs, open_seq, raws = [], {}, []
    arrived = collided = 0
    for t in range(args.horizon):
        live = list(env.agents)
        raw = np.stack([raw_vector(obs[a]) for a in live])
        raws.append(raw)
        vec = torch.from_numpy(normalize(raw))
        with torch.no_grad():
            mean, value = net(vec)
            std = net.log_std.exp()
            sample = mean + std * torch.randn_like(mean)
            logp = torch.distributions.Normal(mean, std).log_prob(sample).sum(1)
        actions = {}
        for k, a in enumerate(live):
            p = env.scene.params(int(a.split("_")[1]))
            actions[a] = command(sample[k].numpy(), p.max_speed, p.max_angular)
            if a not in open_seq:
                open_seq[a] = len(seqs)
                seqs.append({"vec": [], "act": [], "logp": [], "value": [], "reward": [], "done": False, "last": 0.0})
            s = seqs[open_seq[a]]
            s["vec"].append(vec[k].numpy()); s["act"].append(sample[k].numpy())
            s["logp"].append(float(logp[k])); s["value"].append(float(value[k]))
        obs, rew, term, trunc, infos = env.step(actions)
        for a in live:
            s = seqs[open_seq[a]]
            s["reward"].append(rew[a])
            if term[a] or trunc[a]:
                arrived += infos[a]["status"] == "arrived"
                collided += infos[a]["status"] == "collided"
                s["done"] = term[a]  # the time limit is not a terminal state: bootstrap it
                if trunc[a]:
                    v = torch.from_numpy(normalize(raw_vector(obs[a])[None]))
                    with torch.no_grad():
                        s["last"] = float(net.value(v)[0])
                del open_seq[a]
        if not env.agents:
            obs, _ = env.reset()
            open_seq = {}
    # Sequences still open at the horizon bootstrap from the value of their last observation.
    for a, k in open_seq.items():
        v = torch.from_numpy(normalize(raw_vector(obs[a])[None]))
        with torch.no_grad():
            seqs[k]["last"] = float(net.value(v)[0])
    stats.update(np.concatenate(raws).astype(np.float64))
    # ---- advantages (GAE) per sequence
    V: List[np.ndarray]
    A: List[np.ndarray]
    L: List[float]
    V, A, R, L, Ret = [], [], [], [], []
    for s in seqs:
        r, v = np.array(s["reward"]), np.array(s["value"] + [0.0 if s["done"] else s["last"]])
        adv = np.zeros(len(r))
        g = 0.0
        for k in reversed(range(len(r))):
            delta = r[k] + args.gamma * v[k + 1] - v[k]
            g = delta + args.gamma * args.lam * g
            adv[k] = g
        V += s["vec"]; A += s["act"]; L += s["logp"]; R += list(adv); Ret += list(adv + v[:-1])
    vec = torch.from_numpy(np.stack(V)); act = torch.from_numpy(np.stack(A))
    old_logp = torch.tensor(L); adv = torch.tensor(R, dtype=torch.float32); ret = torch.tensor(Ret, dtype=torch.float32)
    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    # ---- PPO update
    n = len(vec)
    for _ in range(args.epochs):
        perm = torch.from_numpy(rng.permutation(n))
        for b in range(0, n, args.minibatch):
            idx = perm[b:b + args.minibatch]
            mean, value = net(vec[idx])
            dist = torch.distributions.Normal(mean, net.log_std.exp())
            logp = dist.log_prob(act[idx]).sum(1)
            ratio = (logp - old_logp[idx]).exp()
            pg = -torch.min(ratio * adv[idx], ratio.clamp(1 - args.clip, 1 + args.clip) * adv[idx]).mean()
            vloss = ((value - ret[idx]) ** 2).mean()
            loss = pg + 0.5 * vloss - 1e-3 * dist.entropy().sum(1).mean()
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 0.5)
            opt.step()
    mean_reward = float(np.mean([x for s in seqs for x in s["reward"]]))
    log.append({"iteration": it + 1, "agent_steps": n, "mean_reward": mean_reward, "arrived": arrived,
                "collided": collided, "loss": float(loss)})
    print(f"iteration {it + 1}: {n} agent-steps, mean reward {mean_reward:.4f}, arrived {arrived}, "
          f"collided {collided}, loss {float(loss):.4f}", flush=True)
    if not np.isfinite(float(loss)):
        raise SystemExit("the loss is not finite")
if args.out:
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "log.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(log[0]))
        w.writeheader()
        w.writerows(log)
    # The normalisation the last update was trained on (not the statistics updated after it).
    torch.save({"state_dict": net.state_dict(), "obs_mean": normalize.mean, "obs_inv_std": normalize.inv_std},
               os.path.join(args.out, "model.pth"))
