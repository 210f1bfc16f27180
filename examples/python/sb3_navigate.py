#!/usr/bin/env python3
"""Stable-Baselines3 PPO on mnav/Navigate-v0: one learning robot crossing a
circle among robots driven by ORCA, trained by a maintained RL library on the
Gymnasium environment. Writes the learning curve (curve.csv, curve.png) and
the trained model (model.zip) to --out.

    python examples/python/sb3_navigate.py --timesteps 200000 --out /tmp/sb3

(PYTHONPATH=build/python in a build tree; nothing once mnav is installed with
pip.) Stable-Baselines3 2.4.1 runs on Debian's torch 1.13;
python/requirements-nodeps.txt says how ./dev setup installs it.
"""
from __future__ import annotations

import argparse
import csv
import os
from typing import List, Tuple

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

import mnav


class EpisodeLog(BaseCallback):
    """Every finished episode's return, length and outcome, in order."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: List[Tuple[int, float, int, str]] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            if "episode" in info:
                # A robot still active at the end met the TimeLimit wrapper's limit.
                status = str(info.get("status", ""))
                self.rows.append((self.num_timesteps, float(info["episode"]["r"]), int(info["episode"]["l"]),
                                  "time_limit" if status == "active" else status))
        return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", default="circle")
    ap.add_argument("--agents", type=int, default=6)
    ap.add_argument("--others", default="orca", help="the policy of the other robots (any registered one)")
    ap.add_argument("--envs", type=int, default=4, help="environments stepped side by side")
    ap.add_argument("--timesteps", type=int, default=100_000)
    ap.add_argument("--n-steps", type=int, default=256, help="PPO rollout length per environment")
    ap.add_argument("--max-steps", type=int, default=300, help="episode length limit (Gymnasium's TimeLimit)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    torch.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)

    def make(i: int):
        return lambda: gymnasium.make("mnav/Navigate-v0", family=args.family, agents=args.agents,
                                      others=args.others, seed=args.seed + 1000 * i,
                                      max_episode_steps=args.max_steps)

    # info_keywords: the outcome ("arrived", "collided", "stuck") of each episode.
    env = VecMonitor(DummyVecEnv([make(i) for i in range(args.envs)]), info_keywords=("status",))
    model = PPO("MultiInputPolicy", env, n_steps=args.n_steps, batch_size=min(256, args.n_steps * args.envs),
                learning_rate=3e-4, gamma=0.99, seed=args.seed, verbose=0, device="cpu")
    log = EpisodeLog()
    model.learn(total_timesteps=args.timesteps, callback=log)
    model.save(os.path.join(args.out, "model.zip"))

    path = os.path.join(args.out, "curve.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["timesteps", "return", "length", "status"])
        w.writerows(log.rows)
    os.replace(path + ".tmp", path)
    if log.rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        t = np.array([r[0] for r in log.rows])
        ret = np.array([r[1] for r in log.rows])
        k = max(1, len(ret) // 20)
        smooth = np.convolve(ret, np.ones(k) / k, mode="valid")
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(t, ret, ".", alpha=0.3, label="episode return")
        ax.plot(t[k - 1:], smooth, label=f"mean of {k}")
        ax.set_xlabel("timesteps")
        ax.set_ylabel("return")
        ax.set_title(f"SB3 PPO on mnav/Navigate-v0 ({args.family}, {args.agents} robots, others {args.others})")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "curve.png.tmp.png"), dpi=100)
        os.replace(os.path.join(args.out, "curve.png.tmp.png"), os.path.join(args.out, "curve.png"))
    arrived = sum(1 for r in log.rows if r[3] == "arrived")
    print(f"episodes {len(log.rows)}  arrived {arrived}  "
          f"last-20 mean return {np.mean([r[1] for r in log.rows[-20:]]) if log.rows else float('nan'):.2f}")


if __name__ == "__main__":
    main()
