"""What ``mnav bench`` does, from Python: episodes over families, agent
counts, policies and seeds, run side by side in threads (each episode runs
in C++ with the GIL released), one row per episode."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, Iterable, List, Optional, Tuple, Union

from . import _mnav

#: A policy as bench takes it: a name, a variant ("orca:time_horizon=5") or a PolicySpec.
PolicyLike = Union[str, _mnav.PolicySpec]


def _label(policy):
    if isinstance(policy, _mnav.PolicySpec):
        return policy.type + "".join(f":{k}={v}" for k, v in sorted(policy.params.items()))
    return str(policy)


def bench(policies: Union[PolicyLike, Iterable[PolicyLike]] = ("straight", "orca", "nh-orca"),
          families: Optional[Iterable[str]] = None,
          agents: Union[int, Iterable[int], Dict[str, Iterable[int]], None] = None, seeds: int = 1,
          first_seed: int = 0, threads: int = 1, params: Optional[Dict[str, Any]] = None,
          comm: Any = None) -> Optional[List[Dict[str, Any]]]:
    """Runs every (family, agents, policy, seed) episode; returns a list of dicts
    with the columns of ``mnav bench``'s episodes.csv: policy, family, agents,
    seed, success_rate, collision_rate, stuck_rate, extra_time, average_speed,
    makespan, steps, wall_s.

    policies: names, variants ("orca:time_horizon=5") or PolicySpec objects.
    families: default every benchmark family; agents: an int, a list, or a
    dict {family: [counts]} (default the paper's counts); params: a dict
    given to every policy that declares the parameter (a variant's own value
    wins), as ``--param`` on the command line. ``seeds`` episodes per
    combination, seeds ``first_seed`` on; ``threads`` episodes at a time
    (1..256). ValueError for a bad argument, policy, parameter, family or
    count, before anything runs.

    comm: an mpi4py communicator (``from mpi4py import MPI; comm=MPI.COMM_WORLD``)
    to split the episodes over its ranks, as ``mpirun -np N mnav bench``
    does: rank r runs episode k when k % size == r, and rank 0 gets every
    row, in the order one process gives them; the other ranks get None.
    """
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ValueError("seeds: expected an integer >= 1")
    if isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= 256:
        raise ValueError("threads: expected an integer in 1..256")
    if isinstance(policies, (str, _mnav.PolicySpec)):
        policies = [policies]
    specs = []
    for p in policies:
        if isinstance(p, _mnav.PolicySpec):
            name, given = p.type, dict(p.params)
        else:
            name, given = str(p).split(":")[0], {}
            for item in str(p).split(":")[1:]:
                k, sep, v = item.partition("=")
                if not sep or not k:
                    raise ValueError(f"policies: '{p}': expected NAME or NAME:KEY=VALUE[:KEY=VALUE...]")
                given[k] = v
        if params:
            declared = {q["name"] for e in _mnav.policies() if e["name"] == name for q in e["params"]}
            for k, v in _mnav.PolicySpec("x", params).params.items():
                if k in declared:
                    given.setdefault(k, v)
        spec = _mnav.PolicySpec(name, given)  # (a PolicySpec's params are read as a copy: build it whole)
        _mnav._check_policy(spec)  # a bad name or parameter fails before anything runs
        specs.append((_label(p), spec))
    families = list(families) if families is not None else list(_mnav.scenario_families())
    jobs = []
    for fam in families:
        if isinstance(agents, dict):
            counts = agents.get(fam, _mnav.paper_agent_counts(fam))
        elif agents is None:
            counts = _mnav.paper_agent_counts(fam)
        elif isinstance(agents, int):
            counts = [agents]
        else:
            counts = list(agents)
        for n in counts:
            for label, spec in specs:
                for s in range(first_seed, first_seed + seeds):
                    jobs.append((label, spec, fam, int(n), s))
    # Scenarios are generated up front: a bad family or count fails here.
    scenarios = {(f, n, s): _mnav.generate_scenario(f, n, s) for _, _, f, n, s in jobs}

    def run(job):
        label, spec, fam, n, s = job
        t0 = time.perf_counter()
        m = _mnav.run_episode(scenarios[(fam, n, s)], policy=spec, seed=s)
        row = {"policy": label, "family": fam, "agents": n, "seed": s}
        row.update({k: v for k, v in m.to_dict().items() if k not in ("agents", "sim_time")})
        row["wall_s"] = time.perf_counter() - t0
        return row

    if comm is None:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            return list(pool.map(run, jobs))
    try:
        rank, size = int(comm.Get_rank()), int(comm.Get_size())
    except AttributeError:
        raise ValueError("comm: expected an mpi4py communicator (Get_rank, Get_size, gather)") from None
    mine = list(range(rank, len(jobs), size))
    with ThreadPoolExecutor(max_workers=threads) as pool:
        rows = list(pool.map(run, [jobs[index] for index in mine]))
    parts = comm.gather(list(zip(mine, rows)), root=0)
    if rank != 0:
        return None
    out: List[Optional[Dict[str, Any]]] = [None] * len(jobs)
    for part in parts:
        for index, row in part:
            out[index] = row
    return [r for r in out if r is not None]


def summarize(rows: Iterable[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Means per (family, agents, policy) over seeds: a list of dicts.

    Each has family, agents, policy, episodes and the means of success_rate,
    collision_rate, stuck_rate, extra_time and average_speed (NaN values
    left out; NaN when none is left).
    """
    groups: Dict[Tuple[str, int, str], List[Dict[str, Any]]] = {}
    metrics = ("success_rate", "collision_rate", "stuck_rate", "extra_time", "average_speed")
    need = ("family", "agents", "policy") + metrics
    for row, r in enumerate(rows):
        if not isinstance(r, Mapping):
            raise ValueError(f"summarize: row {row} is a {type(r).__name__}, not a mapping like bench()'s rows")
        missing = [f for f in need if f not in r]
        if missing:
            raise ValueError(f"summarize: row {row} lacks {', '.join(missing)} (rows are bench()'s)")
        groups.setdefault((r["family"], r["agents"], r["policy"]), []).append(r)
    out = []
    for (fam, n, pol), rs in groups.items():
        d = {"family": fam, "agents": n, "policy": pol, "episodes": len(rs)}
        for k in metrics:
            vals = [r[k] for r in rs if r[k] is not None and not math.isnan(r[k])]
            d[k] = sum(vals) / len(vals) if vals else math.nan
        out.append(d)
    return out
