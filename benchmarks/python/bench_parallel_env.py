#!/usr/bin/env python3
"""The Python step against the C++ step, in one run.

Times mnav.parallel_env(family="circle", agents=90).step with laser
observations (dicts per robot, fresh arrays), mnav.BatchEnv.step (one
array per field), and bench_env's BM_EnvironmentStep (the same step driven
from C++: mnav::policies::Environment), alternating ROUNDS times; prints
medians and the ratios. Same commands as bench_env: v = 0.6, w = 0.2, from
a fresh circle scene restarted every 50 steps (restarts not timed).

    PYTHONPATH=build/python python3 benchmarks/python/bench_parallel_env.py build/bin/bench_env
"""
import json
import statistics
import subprocess
import sys
import time

import numpy as np

import mnav

BENCH_ENV = sys.argv[1] if len(sys.argv) > 1 else "build/bin/bench_env"
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
AGENTS, STEPS, EPISODES = 90, 50, 6


def time_parallel_env():
    env = mnav.parallel_env(family="circle", agents=AGENTS, seed=0)
    total, n = 0.0, 0
    for _ in range(EPISODES):
        env.reset(seed=0)
        acts = {a: np.array([0.6, 0.2], np.float32) for a in env.possible_agents}
        for _ in range(STEPS):
            live = {a: acts[a] for a in env.agents}
            t0 = time.perf_counter()
            env.step(live)
            total += time.perf_counter() - t0
            n += 1
    return 1e3 * total / n


def time_batch_env():
    b = mnav.BatchEnv(num_envs=1, family="circle", agents=AGENTS, seed=0, autoreset=False)
    acts = np.tile([0.6, 0.2], (AGENTS, 1))
    total, n = 0.0, 0
    for _ in range(EPISODES):
        b.reset(seed=0)
        for _ in range(STEPS):
            t0 = time.perf_counter()
            b.step(acts)
            total += time.perf_counter() - t0
            n += 1
    return 1e3 * total / n


def time_cpp():
    out = subprocess.run([BENCH_ENV, "--benchmark_format=json", "--benchmark_min_time=1"], check=True,
                         capture_output=True, text=True).stdout
    runs = json.loads(out)["benchmarks"]
    return next(r["real_time"] for r in runs if r["name"].startswith("BM_EnvironmentStep/90"))


rows = []
for r in range(ROUNDS):
    rows.append((time_cpp(), time_parallel_env(), time_batch_env()))
    print(f"round {r + 1}: C++ {rows[-1][0]:.3f} ms, parallel_env {rows[-1][1]:.3f} ms, "
          f"BatchEnv {rows[-1][2]:.3f} ms", flush=True)
cpp = statistics.median(x[0] for x in rows)
par = statistics.median(x[1] for x in rows)
bat = statistics.median(x[2] for x in rows)
ratios_p = statistics.median(x[1] / x[0] for x in rows)
ratios_b = statistics.median(x[2] / x[0] for x in rows)
print(f"median step, {AGENTS} robots: C++ {cpp:.3f} ms, parallel_env {par:.3f} ms ({ratios_p:.2f}x), "
      f"BatchEnv {bat:.3f} ms ({ratios_b:.2f}x)")
