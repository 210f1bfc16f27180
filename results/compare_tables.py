#!/usr/bin/env python3
"""Tables II/III side by side from several `mnav bench` runs.

Each argument is LABEL=SUMMARY_CSV[:POLICY]: the rows of that summary.csv
(all policies, or only POLICY, the bench's row name) under the label LABEL
(or the bench's own name when LABEL is empty). The paper's numbers
(results/paper/paper.csv) are printed under each family, as `mnav bench
--reference` does. Writes markdown to stdout.

  results/compare_tables.py =results/paper-tables/summary.csv:local-drl \\
      =results/paper-tables/summary.csv:deepmnavigate \\
      deepmnavigate-paper=results/deepmnavigate-paper/summary.csv
"""
import csv
import os
import sys

FAMILIES = ["circle", "corridor", "room", "random", "evacuation"]
METRICS = [
    ("Success Rate", lambda r: f"{float(r['success_rate']):.3f}"),
    ("Stuck/Collision Rate", lambda r: f"{float(r['stuck_rate']):.3f}/{float(r['collision_rate']):.3f}"),
    ("Extra Time (s)", lambda r: "-" if r["extra_time"] in ("", "-", "nan") else f"{float(r['extra_time']):.2f}"),
    ("Average Speed (m/s)", lambda r: "-" if r["average_speed"] in ("", "-", "nan") else f"{float(r['average_speed']):.3f}"),
]


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    rows = {}  # (label, family, agents) -> row
    labels = []
    seeds = set()
    for arg in argv[1:]:
        label, _, rest = arg.partition("=")
        path, _, only = rest.partition(":")
        if not os.path.exists(path):
            print(f"compare_tables.py: {path}: no such file", file=sys.stderr)
            return 2
        for r in csv.DictReader(open(path)):
            if only and r["policy"] != only:
                continue
            name = label or r["policy"]
            if name not in labels:
                labels.append(name)
            rows[(name, r["family"], int(r["agents"]))] = r
            seeds.add(r["seeds"])
    paper = {}
    ref = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paper", "paper.csv")
    if os.path.exists(ref):
        lines = [l for l in open(ref) if not l.startswith("#")]
        for r in csv.DictReader(lines):
            paper.setdefault(r["method"], {})[(r["family"], int(r["agents"]))] = r
    print(f"Means over {'/'.join(sorted(seeds))} seed(s) per cell.\n")
    for fam in FAMILIES:
        counts = sorted({a for (_, f, a) in rows if f == fam})
        if not counts:
            continue
        print(f"### {fam}\n")
        print("| Metrics | Methods | " + " | ".join(str(a) for a in counts) + " |")
        print("|---|---|" + "---|" * len(counts))
        for mname, fmt in METRICS:
            first = True
            for lab in labels:
                cells = [fmt(rows[(lab, fam, a)]) if (lab, fam, a) in rows else "" for a in counts]
                print(f"| {mname if first else ''} | {lab} | " + " | ".join(cells) + " |")
                first = False
            for method, table in paper.items():
                if not any((fam, a) in table for a in counts):
                    continue
                cells = []
                for a in counts:
                    p = table.get((fam, a))
                    try:
                        cells.append(fmt(p) if p else "")
                    except ValueError:  # "-": not reported
                        cells.append("-")
                print(f"| | *{method}* | " + " | ".join(cells) + " |")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
