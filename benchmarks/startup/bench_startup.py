#!/usr/bin/env python3
"""Start-up and whole-command cost of the mnav tool, side by side.

    python3 benchmarks/startup/bench_startup.py BUILD_DIR [RUNS]

Runs each command RUNS times (default 15), interleaved so that the shared
machine's load falls on all alike, and prints the median wall time, the
median CPU time and the peak resident memory (GNU time's %M) as a
Markdown table. The references run in the same loop: `/bin/true` (the cost
of starting any process) and RVO2's own Circle example (built from
../shared/reference with its build.sh into /tmp/rvo2-ref) beside mnav's
version of that scene (scenarios/orca_circle_250.yaml: contacts within one
radius are not collisions, as the reference does not stop agents on
contact). Nothing here is timed by the test suite.
"""
import os
import statistics
import subprocess
import sys
import time

build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build")
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 15
src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
mnav = os.path.join(build, "bin", "mnav")
ref_dir = "/tmp/rvo2-ref"
ref_build = os.path.join(src, "..", "shared", "reference", "build.sh")
if not os.path.exists(os.path.join(ref_dir, "Circle")) and os.path.exists(ref_build):
    subprocess.run(["bash", ref_build, ref_dir], check=True, stdout=subprocess.DEVNULL)
circle = os.path.join(src, "scenarios", "orca_circle_250.yaml")
# A run that is nearly all start-up: two robots, one step (time_limit 0.1 s).
tiny = "/tmp/mnav-bench-startup-tiny.yaml"
text = subprocess.run([mnav, "scenario", "circle", "--agents", "2"], check=True, capture_output=True, text=True).stdout
with open(tiny, "w") as f:
    f.write(text.replace("time_limit: 80", "time_limit: 0.1"))

commands = [
    ("/bin/true (any process)", ["/bin/true"]),
    ("mnav --help", [mnav, "--help"]),
    ("mnav plugins", [mnav, "plugins"]),
    ("mnav run (one step) --policy orca", [mnav, "run", tiny, "--policy", "orca"]),
    # --out draws (trajectories.png/.svg): the renderer, cairo, is opened.
    ("mnav run (one step) --policy orca --out DIR", [mnav, "run", tiny, "--policy", "orca", "--out", "/tmp/mnav-bench-startup-out"]),
    ("mnav run (one step) --policy local-drl", [mnav, "run", tiny, "--policy", "local-drl"]),
    ("mnav run default.yaml --policy orca", [mnav, "run", os.path.join(src, "scenarios", "default.yaml"), "--policy", "orca"]),
]
if os.path.exists(os.path.join(ref_dir, "Circle")):
    commands += [
        ("RVO2 Circle (reference)", [os.path.join(ref_dir, "Circle")]),
        ("mnav run orca_circle_250.yaml", [mnav, "run", circle]),
        ("mnav run orca_circle_250.yaml --threads 2", [mnav, "run", circle, "--threads", "2"]),
    ]
# The circle is long; fewer runs of it.
long_runs = max(3, runs // 3)

def once(cmd):
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        sys.exit(f"bench_startup: {' '.join(cmd)} failed (status {status})")
    return wall, ru.ru_utime + ru.ru_stime

def peak_rss_mb(cmd):
    # GNU time's %M: the child's own peak (ru_maxrss of a child forked from
    # this Python would count the interpreter's pages from before exec).
    r = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True, check=True)
    return int(r.stderr.strip().splitlines()[-1]) / 1024

res = {name: [] for name, _ in commands}
for r in range(runs):
    for name, cmd in commands:
        if ("Circle" in name or "circle" in name) and r >= long_runs:
            continue
        res[name].append(once(cmd))

print(f"| command | median wall (ms) | median CPU (ms) | peak RSS (MB) | runs |")
print(f"|---|---|---|---|---|")
for name, cmd in commands:
    v = res[name]
    print(f"| {name} | {statistics.median(x[0] for x in v) * 1e3:.1f} | "
          f"{statistics.median(x[1] for x in v) * 1e3:.1f} | {peak_rss_mb(cmd):.1f} | {len(v)} |")
true = statistics.median(x[0] for x in res["/bin/true (any process)"])
print()
for name in ("mnav --help", "mnav plugins", "mnav run (one step) --policy orca"):
    print(f"{name}: {statistics.median(x[0] for x in res[name]) / true:.1f}x /bin/true's wall time")
if "RVO2 Circle (reference)" in res:
    ref = statistics.median(x[0] for x in res["RVO2 Circle (reference)"])
    for name in ("mnav run orca_circle_250.yaml", "mnav run orca_circle_250.yaml --threads 2"):
        print(f"\n{name}: {statistics.median(x[0] for x in res[name]) / ref:.2f}x the reference's wall time")
