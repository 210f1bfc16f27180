#!/usr/bin/env python3
"""mnav beside VMAS: step throughput on the same circle crossing, in one run.

What is compared
    N disc robots on a circle, each with the antipodal point as its goal,
    stepped with no policy cost: every robot commands its velocity straight
    at its goal (mnav's built-in "straight" policy; in VMAS the same rule
    computed with torch, vectorised over robots and scenes, inside the
    timed loop as mnav's policy is inside its step). A batch of B
    independent scenes is stepped together: in VMAS one environment with
    num_envs=B (its vectorisation), in mnav B `mnav.Simulation` objects
    stepped one after another (or split over Python threads, see below).
    Reported: wall milliseconds per step of the whole batch, robot-steps per
    second (N * B * steps / seconds) and the ratio mnav / VMAS of
    robot-steps per second (> 1: mnav is faster). Medians over --repeats
    repetitions, the two simulators alternating within each repetition so
    both see the same load on a shared machine.

Assumptions
    - Robots: radius 0.12 m, top speed 1 m/s (mnav's default AgentParams),
      dt = 0.1 s in both, one integration step per step (VMAS substeps=1,
      its default).
    - Kinematics: mnav robots are HOLONOMIC (the velocity command is applied
      at once, clipped to max_speed), the closer match to VMAS's holonomic
      point-mass discs (--mnav-kinematics differential for mnav's default
      unicycle; robots then start facing their goals). VMAS robots are its
      default force-driven point masses (mass 1, world drag 0.25): the
      action (the velocity wanted, |u| <= 1 m/s) is scaled by
      u_multiplier = drag / dt, so its steady-state speed is the commanded
      one, and the speed is clamped to max_speed = 1 m/s.
    - Collisions are on in both, each simulator's own: mnav detects
      overlapping discs after each step and stops the robots involved
      (status collided, they stay as obstacles); VMAS applies its default
      soft contact forces between all colliding pairs (collide=True, its
      per-pair broad phase runs every step). The circle is large enough
      that no two robots touch during the warm-up and timed steps (radius
      max(0.84 N / 2 pi, the radius at which neighbours would touch plus
      the distance driven plus 1 m)), so both simulators step a scene of
      robots that are all still driving and the cost compared is the step
      itself, not the aftermath of a pile-up. --check verifies it.
    - VMAS scenario: N agents only (goals kept as a tensor, not as landmark
      entities, which would quadruple VMAS's pair loop); observation =
      position relative to the goal, reward 0, as cheap as the API allows.
      Timed call: `env.step(actions)` (actions computed in the loop).
      mnav timed call: `Simulation.step()` (policy act, integrate, contacts).
    - Threads: --threads T sets torch.set_num_threads(T) for VMAS; mnav runs
      its B scenes on min(T, B) Python threads (step() releases the GIL),
      and a single scene with Simulation(threads=T) (its act phase). T = 1:
      everything on the calling thread.
    - Construction, reset and --warmup steps are not timed. A measurement
      that would exceed --budget seconds runs fewer timed steps (and fewer
      warm-up steps) and says so; one whose single step already exceeds
      the budget is skipped and listed.

Run (from the repository root):

    PYTHONPATH=build/python .venv/bin/python benchmarks/python/peers_vmas.py \
        --agents 10,100,1000 --batches 1,8,64 --steps 100 --repeats 5 --threads 1 --json /tmp/peers_vmas.json

    # correctness at small sizes: robots approach their goals, nobody touches
    PYTHONPATH=build/python .venv/bin/python benchmarks/python/peers_vmas.py --check --agents 10,100 --batches 1,8
"""
import argparse
import gc
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import threading
import time

import numpy as np
import torch

import mnav
import vmas
from vmas.simulator.core import Agent, Sphere, World
from vmas.simulator.scenario import BaseScenario
from vmas.simulator.utils import DRAG

DT = 0.1
RADIUS = 0.12     # mnav's default AgentParams radius (m)
MAX_SPEED = 1.0   # mnav's default AgentParams max_speed (m/s)
SPACING = 0.84    # arc between neighbours on the circle (m), mnav's circle family beyond 70 robots


def circle_radius(n, driven):
    """The circle's radius for n robots that drive `driven` metres toward the centre.

    0.84 m between neighbours, or larger: while the robots close in, the
    gap between neighbours shrinks with the radius; they would touch at
    n * 2R / 2 pi (plus a margin), so start at least `driven` + 1 m beyond that.
    """
    touch = n * (2.0 * RADIUS + 0.05) / (2.0 * math.pi)
    return max(n * SPACING / (2.0 * math.pi), touch + driven + 1.0)


def circle_layout(n, radius):
    """Starts (n, 2), antipodal goals (n, 2) and headings toward the goal (n,)."""
    a = 2.0 * math.pi * np.arange(n) / n
    starts = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    return starts, -starts, a + math.pi


# ---------------------------------------------------------------- mnav

def mnav_scenario(n, radius, kinematics):
    robot = mnav.AgentParams(radius=RADIUS, max_speed=MAX_SPEED, kinematics=kinematics)
    # The time limit is far beyond the steps run: nobody is marked stuck.
    config = mnav.SceneConfig(dt=DT, time_limit=max(100.0, 10.0 * radius))
    sc = mnav.Scenario(name=f"peers-circle-{n}", config=config, robot=robot, policy="straight")
    starts, goals, headings = circle_layout(n, radius)
    for s, g, th in zip(starts, goals, headings):
        sc.add_agent(start=(float(s[0]), float(s[1])), goal=(float(g[0]), float(g[1])), theta=float(th))
    sc.validate()
    return sc


class MnavBatch:
    """B independent mnav simulations of one scenario, stepped together."""

    def __init__(self, scenario, batch, threads):
        # One scene and several threads: the simulation's own pool (act
        # phase); several scenes: one Python thread per share of scenes.
        per_sim = threads if batch < threads else 1
        self.sims = [mnav.Simulation(scenario, policy="straight", threads=per_sim) for _ in range(batch)]
        self.workers = min(threads, batch)

    def run(self, steps):
        """Steps every scene `steps` times; wall seconds."""
        if self.workers == 1:
            sims = self.sims
            t0 = time.perf_counter()
            for _ in range(steps):
                for s in sims:
                    s.step()
            return time.perf_counter() - t0
        # Scenes are independent: each thread steps its share to the end.
        shares = [self.sims[k::self.workers] for k in range(self.workers)]
        start = threading.Barrier(self.workers + 1)

        def work(mine):
            start.wait()
            for _ in range(steps):
                for s in mine:
                    s.step()

        ts = [threading.Thread(target=work, args=(m,)) for m in shares]
        for t in ts:
            t.start()
        start.wait()
        t0 = time.perf_counter()
        for t in ts:
            t.join()
        return time.perf_counter() - t0

    def positions(self):
        """(B, N, 2) positions and goals, and the number of robots not active."""
        pos, goal, stopped = [], [], 0
        for s in self.sims:
            st = s.state()
            pos.append(np.stack([st["x"], st["y"]], axis=1))
            goal.append(np.stack([st["goal_x"], st["goal_y"]], axis=1))
            stopped += int(np.count_nonzero(st["status"] != int(mnav.AgentStatus.ACTIVE)))
            del st
        return np.array(pos), np.array(goal), stopped


# ---------------------------------------------------------------- VMAS

class CircleCrossing(BaseScenario):
    """N collidable disc agents on a circle, goals antipodal (a VMAS scenario)."""

    def make_world(self, batch_dim, device, **kwargs):
        self.n_agents = kwargs.pop("n_agents")
        self.radius = kwargs.pop("circle_radius")
        world = World(batch_dim, device, dt=DT, substeps=1)
        for i in range(self.n_agents):
            # Holonomic point mass (VMAS's default dynamics); the action is
            # scaled so its steady-state speed under the world's drag is the
            # velocity commanded: v = 0.75 v + dt * (drag / dt) * u -> v = u.
            agent = Agent(name=f"robot_{i}", shape=Sphere(radius=RADIUS), collide=True,
                          max_speed=MAX_SPEED, u_range=MAX_SPEED, u_multiplier=DRAG / DT)
            agent.index = i  # its column in the goal tensor
            world.add_agent(agent)
        starts, goals, _ = circle_layout(self.n_agents, self.radius)
        self.starts = torch.tensor(starts, dtype=torch.float32, device=device)  # (N, 2)
        # Goals as one (B, N, 2) tensor: what the straight rule reads.
        self.goals = torch.tensor(goals, dtype=torch.float32, device=device).unsqueeze(0).expand(batch_dim, -1, -1)
        return world

    def reset_world_at(self, env_index=None):
        for i, agent in enumerate(self.world.agents):
            p = self.starts[i]
            if env_index is None:
                p = p.unsqueeze(0).expand(self.world.batch_dim, -1)
            agent.set_pos(p, batch_index=env_index)
            agent.set_vel(torch.zeros_like(p), batch_index=env_index)

    def observation(self, agent):
        return agent.state.pos - self.goals[:, agent.index]

    def reward(self, agent):
        return torch.zeros(self.world.batch_dim, device=self.world.device)


class VmasBatch:
    """One VMAS environment of B vectorised scenes and the straight rule."""

    def __init__(self, n, radius, batch):
        self.env = vmas.make_env(scenario=CircleCrossing(), num_envs=batch, device="cpu", continuous_actions=True,
                                 clamp_actions=True, n_agents=n, circle_radius=radius, seed=0)
        self.scenario = self.env.scenario
        self.agents = self.env.world.agents

    def reset(self):
        self.env.reset()

    def actions(self):
        """Straight to the goal at top speed, never overshooting (mnav's rule), for every robot and scene."""
        pos = torch.stack([a.state.pos for a in self.agents], dim=1)  # (B, N, 2)
        d = self.scenario.goals - pos
        dist = torch.linalg.vector_norm(d, dim=-1, keepdim=True)
        speed = torch.clamp(dist / DT, max=MAX_SPEED)
        u = d * (speed / dist.clamp_min(1e-9))
        return list(u.unbind(dim=1))

    def run(self, steps):
        env = self.env
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(self.actions())
        return time.perf_counter() - t0

    def positions(self):
        pos = torch.stack([a.state.pos for a in self.agents], dim=1)
        return pos.numpy().astype(np.float64), self.scenario.goals.numpy().astype(np.float64)


# ---------------------------------------------------------------- measuring

def min_gap(pos):
    """Smallest centre distance between two robots of the same scene, over (B, N, 2)."""
    best = math.inf
    for p in pos:
        d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
        np.fill_diagonal(d, np.inf)
        best = min(best, float(d.min()))
    return best


def plan_steps(probe, steps, warmup, budget):
    """Timed and warm-up steps that fit the budget, given one step's seconds; None: skip."""
    if probe > budget:
        return None
    timed = steps if probe * steps <= budget else max(1, int(budget / probe))
    warm = warmup if probe * warmup <= 0.25 * budget else max(1, int(0.25 * budget / probe))
    return timed, warm


def machine():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = next((l.split(":", 1)[1].strip() for l in out.splitlines() if l.startswith("Model name")), "?")
    except OSError:
        model = "?"
    return {"cpu": model, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform()}


def versions():
    return {"mnav": mnav.__version__, "vmas": vmas.__version__, "torch": torch.__version__,
            "numpy": np.__version__}


def measure_cell(n, batch, threads, args, kinematics):
    """Both simulators at one (N, B, threads); a dict of raw times and medians."""
    driven = (args.warmup + args.steps) * DT * MAX_SPEED
    radius = circle_radius(n, driven)
    scenario = mnav_scenario(n, radius, kinematics)
    torch.set_num_threads(threads)
    cell = {"agents": n, "batch": batch, "threads": threads, "circle_radius": radius, "notes": []}

    # Probes: one step of each from a fresh scene, to plan step counts.
    mb = MnavBatch(scenario, batch, threads)
    mnav_probe = mb.run(1)
    del mb
    vb = VmasBatch(n, radius, batch)
    vb.reset()
    vmas_probe = vb.run(1)
    plans = {}
    for name, probe in (("mnav", mnav_probe), ("vmas", vmas_probe)):
        plan = plan_steps(probe, args.steps, args.warmup, args.budget)
        plans[name] = plan
        if plan is None:
            cell["notes"].append(f"{name}: skipped (one step took {probe:.1f} s > budget {args.budget:g} s)")
        elif plan[0] != args.steps:
            cell["notes"].append(f"{name}: {plan[0]} timed steps, {plan[1]} warm-up (one step ~{probe:.2f} s; "
                                 f"budget {args.budget:g} s)")
    cell["plan"] = {k: (None if v is None else {"steps": v[0], "warmup": v[1]}) for k, v in plans.items()}

    times = {"mnav": [], "vmas": []}
    for _ in range(args.repeats):
        # Alternate within each repetition: both see the same load.
        if plans["mnav"] is not None:
            timed, warm = plans["mnav"]
            mb = MnavBatch(scenario, batch, threads)
            mb.run(warm)
            times["mnav"].append(mb.run(timed) / timed)
            del mb
        if plans["vmas"] is not None:
            timed, warm = plans["vmas"]
            vb.reset()
            vb.run(warm)
            times["vmas"].append(vb.run(timed) / timed)
        gc.collect()
    del vb
    gc.collect()

    cell["seconds_per_step"] = times
    for name in ("mnav", "vmas"):
        if times[name]:
            med = statistics.median(times[name])
            cell[f"{name}_ms_per_step"] = 1e3 * med
            cell[f"{name}_robot_steps_per_s"] = n * batch / med
        else:
            cell[f"{name}_ms_per_step"] = None
            cell[f"{name}_robot_steps_per_s"] = None
    if cell["mnav_robot_steps_per_s"] and cell["vmas_robot_steps_per_s"]:
        cell["ratio"] = cell["mnav_robot_steps_per_s"] / cell["vmas_robot_steps_per_s"]
    else:
        cell["ratio"] = None
    return cell


def check_cell(n, batch, args, kinematics):
    """Runs warm-up + steps in both and prints distances to goal, stops and the closest pair."""
    driven = (args.warmup + args.steps) * DT * MAX_SPEED
    radius = circle_radius(n, driven)
    total = args.warmup + args.steps
    mb = MnavBatch(mnav_scenario(n, radius, kinematics), batch, 1)
    p0, g, _ = mb.positions()
    before = float(np.linalg.norm(p0 - g, axis=-1).mean())
    mb.run(total)
    p1, g, stopped = mb.positions()
    after = float(np.linalg.norm(p1 - g, axis=-1).mean())
    print(f"mnav  N={n:<5} B={batch:<3} R={radius:6.2f} m: mean distance to goal {before:7.3f} -> {after:7.3f} m "
          f"after {total} steps (expected -{total * DT * MAX_SPEED:.1f} m); robots stopped: {stopped}; "
          f"closest pair {min_gap(p1):.3f} m (touch < {2 * RADIUS:.2f})")
    vb = VmasBatch(n, radius, batch)
    vb.reset()
    p0, g = vb.positions()
    before = float(np.linalg.norm(p0 - g, axis=-1).mean())
    gap = math.inf
    for _ in range(total):
        vb.run(1)
        gap = min(gap, min_gap(vb.positions()[0])) if n <= 200 else gap
    p1, g = vb.positions()
    after = float(np.linalg.norm(p1 - g, axis=-1).mean())
    speed = float(torch.stack([a.state.vel for a in vb.agents], 1).norm(dim=-1).mean())
    if n > 200:
        gap = min_gap(p1)
    print(f"VMAS  N={n:<5} B={batch:<3} R={radius:6.2f} m: mean distance to goal {before:7.3f} -> {after:7.3f} m "
          f"after {total} steps; final mean speed {speed:.3f} m/s; closest pair over the run {gap:.3f} m")


def fmt(x, spec):
    return "skipped" if x is None else format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agents", default="10,100,1000", help="robot counts N, comma-separated")
    ap.add_argument("--batches", default="1,8,64", help="scenes stepped together B, comma-separated")
    ap.add_argument("--steps", type=int, default=100, help="timed steps per repetition")
    ap.add_argument("--warmup", type=int, default=10, help="untimed steps before the timed ones")
    ap.add_argument("--repeats", type=int, default=5, help="repetitions (medians reported)")
    ap.add_argument("--threads", default="1", help="thread counts, comma-separated (e.g. 1,2)")
    ap.add_argument("--budget", type=float, default=30.0,
                    help="seconds one timed measurement may take; slower ones run fewer steps")
    ap.add_argument("--max-robots", type=int, default=64000,
                    help="skip (N, B) with N * B above this")
    ap.add_argument("--mnav-kinematics", choices=["holonomic", "differential"], default="holonomic")
    ap.add_argument("--json", metavar="PATH", help="write the raw numbers here")
    ap.add_argument("--check", action="store_true",
                    help="check the scenes instead of timing: robots approach their goals, nobody touches")
    args = ap.parse_args()
    agents = [int(x) for x in args.agents.split(",")]
    batches = [int(x) for x in args.batches.split(",")]
    thread_counts = [int(x) for x in args.threads.split(",")]
    kinematics = mnav.Kinematics.HOLONOMIC if args.mnav_kinematics == "holonomic" else mnav.Kinematics.DIFFERENTIAL

    if args.check:
        torch.set_num_threads(1)
        for n in agents:
            for b in batches:
                check_cell(n, b, args, kinematics)
        return

    info = {"machine": machine(), "versions": versions(), "command": " ".join(sys.argv),
            "dt": DT, "radius": RADIUS, "max_speed": MAX_SPEED, "mnav_kinematics": args.mnav_kinematics,
            "steps": args.steps, "warmup": args.warmup, "repeats": args.repeats, "budget": args.budget}
    cells, skipped = [], []
    for t in thread_counts:
        for n in agents:
            for b in batches:
                if n * b > args.max_robots:
                    skipped.append(f"N={n} B={b}: N*B = {n * b} > --max-robots {args.max_robots}")
                    continue
                cell = measure_cell(n, b, t, args, kinematics)
                cells.append(cell)
                print(f"  measured N={n} B={b} T={t}: mnav {fmt(cell['mnav_ms_per_step'], '.3f')} ms, "
                      f"VMAS {fmt(cell['vmas_ms_per_step'], '.3f')} ms per step", file=sys.stderr, flush=True)

    v = info["versions"]
    print(f"mnav {v['mnav']} vs VMAS {v['vmas']} (torch {v['torch']}), {info['machine']['cpu']}, "
          f"{info['machine']['cores']} cores; dt {DT} s, {args.steps} timed steps after {args.warmup} warm-up, "
          f"median of {args.repeats}; mnav robots {args.mnav_kinematics}\n")
    print("| N | batch | threads | mnav ms/step | VMAS ms/step | mnav robot-steps/s | VMAS robot-steps/s | ratio |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for c in cells:
        mark = "*" if c["notes"] else ""
        print(f"| {c['agents']} | {c['batch']} | {c['threads']} | {fmt(c['mnav_ms_per_step'], '.3f')} | "
              f"{fmt(c['vmas_ms_per_step'], '.1f')}{mark} | {fmt(c['mnav_robot_steps_per_s'], ',.0f')} | "
              f"{fmt(c['vmas_robot_steps_per_s'], ',.0f')} | "
              f"{'n/a' if c['ratio'] is None else format(c['ratio'], ',.0f' if c['ratio'] >= 100 else ',.1f') + '×'} |")
    notes = [f"N={c['agents']} B={c['batch']} T={c['threads']}: {s}" for c in cells for s in c["notes"]]
    if notes or skipped:
        print()
        for s in notes:
            print(f"* {s}")
        for s in skipped:
            print(f"- not run: {s}")
    print("\nratio = mnav robot-steps/s / VMAS robot-steps/s; ms/step = one step of all `batch` scenes; "
          "circle radius per N: " + ", ".join(sorted({f"N={c['agents']}: {c['circle_radius']:.1f} m" for c in cells},
                                                     key=lambda s: int(s.split('=')[1].split(':')[0]))))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({**info, "cells": cells, "skipped": skipped}, f, indent=1)


if __name__ == "__main__":
    main()
