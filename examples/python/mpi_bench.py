#!/usr/bin/env python3
"""mnav.bench over MPI ranks with mpi4py (Debian's python3-mpi4py): the
episodes are split over the ranks and rank 0 prints the summary, the same
numbers as one process gives (docs/distributed.md).

    mpirun -np 2 python3 examples/python/mpi_bench.py --seeds 4 --out rows.csv

(PYTHONPATH=build/python in a build tree; add --allow-run-as-root to mpirun
as root.)
"""
from __future__ import annotations

import argparse
import csv
import os

from mpi4py import MPI

import mnav


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policies", default="orca,nh-orca")
    ap.add_argument("--families", default="circle,room")
    ap.add_argument("--agents", type=int, default=8)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", help="write every episode's row to this CSV (rank 0)")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    rows = mnav.bench(policies=args.policies.split(","), families=args.families.split(","), agents=args.agents,
                      seeds=args.seeds, comm=comm)
    if rows is None:  # not rank 0: its episodes went to rank 0
        return
    for r in mnav.summarize(rows):
        print(f"{r['family']:>8} {r['agents']:>4} {r['policy']:>10}  success {r['success_rate']:.3f}  "
              f"collision {r['collision_rate']:.3f}")
    if args.out:
        with open(args.out + ".tmp", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        os.replace(args.out + ".tmp", args.out)
    print(f"{len(rows)} episodes on {comm.Get_size()} rank(s)")


if __name__ == "__main__":
    main()
