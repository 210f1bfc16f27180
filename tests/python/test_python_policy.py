"""Policies written in Python drive every runner (docs/python.md, "Policies
in Python"). Oracles: a hand-computed episode, the same policy written in
C++ (`straight` for holonomic robots), and properties that must hold
(determinism, one instance per group, errors named)."""
import math

import numpy as np
import pytest

import mnav

ONE = """
dt: 0.1
time_limit: 20
robot: {radius: 0.1, max_speed: 1, max_angular: 1, kinematics: holonomic}
agents:
  - {start: [0, 0, 0], goal: [3.05, 0]}
"""


class Constant(mnav.Policy):
    """(1, 0) for everyone, and a record of what mnav handed over."""
    made = 0

    def __init__(self):
        Constant.made += 1
        self.resets, self.calls = [], 0

    def reset(self, seed, agents):
        self.resets.append((seed, list(agents)))
        Constant.last_reset = (seed, list(agents))

    def act(self, obs):
        self.calls += 1
        assert obs["position"].shape == (len(obs["agents"]), 2)
        return np.tile([1.0, 0.0], (len(obs["agents"]), 1))


def test_hand_computed_episode():
    # 1 m/s along x from 0 towards 3.05; arrival when closer than 0.1 m: after
    # step 30 (x = 3.0, 0.05 away; after step 29, x = 2.9 is 0.15 away).
    mnav.register_policy("py-constant", Constant)
    sim = mnav.Simulation(mnav.parse_scenario(ONE), policy="py-constant")
    sim.run()
    scene = sim.scene
    assert scene.status_name(0) == "arrived"
    assert scene.end_time(0) == pytest.approx(3.0, abs=1e-12)
    assert scene.path_length(0) == pytest.approx(3.0, abs=1e-9)


def seek(obs):
    """straight's rule for holonomic robots, in numpy: at the goal at full speed, never past it."""
    d = obs["goal"] - obs["position"]
    dist = np.linalg.norm(d, axis=1, keepdims=True)
    speed = np.minimum(obs["max_speed"][:, None], dist / obs["dt"])
    return np.where(dist > 0, d / np.maximum(dist, 1e-300) * speed, 0.0)


def same(a, b):
    return all((x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
               for x, y in zip(a.values(), b.values())) and a.keys() == b.keys()


def test_callable_matches_the_cpp_rule_and_is_deterministic():
    mnav.register_policy("py-seek", seek)
    sc = mnav.parse_scenario("""
dt: 0.1
time_limit: 30
robot: {radius: 0.12, max_speed: 1, max_angular: 1, kinematics: holonomic}
agents:
  - {start: [-4, 0, 0], goal: [4, 0.5]}
  - {start: [-4, 2, 0], goal: [3, 2.8]}
  - {start: [3, -3, 0], goal: [-3, -2]}
""")
    ours = mnav.run_episode(sc, policy="py-seek", seed=1).to_dict()
    again = mnav.run_episode(sc, policy="py-seek", seed=1).to_dict()
    assert same(ours, again)
    # Free space, no one in the way: the same trips as `straight` in C++.
    ref = mnav.run_episode(sc, policy="straight", seed=1).to_dict()
    assert ours["success_rate"] == ref["success_rate"] == 1.0
    assert ours["makespan"] == pytest.approx(ref["makespan"], abs=0.1 + 1e-9)


def test_bench_and_threads():
    rows1 = mnav.bench(policies=["py-seek", "orca"], families=["circle"], agents=[6], seeds=2, threads=1)
    rows2 = mnav.bench(policies=["py-seek", "orca"], families=["circle"], agents=[6], seeds=2, threads=2)
    strip = lambda rows: sorted((tuple((k, str(v)) for k, v in r.items() if k != "wall_s")) for r in rows)
    assert strip(rows1) == strip(rows2)
    assert any(r["policy"] == "py-seek" for r in rows1)


def test_one_instance_per_group_with_the_group_seed():
    Constant.made = 0
    sc = mnav.parse_scenario(ONE + "  - {start: [0, 2, 0], goal: [3.05, 2], policy: {type: straight}}\n"
                                   "  - {start: [0, 4, 0], goal: [3.05, 4]}\n")
    sc.policy = mnav.PolicySpec("py-constant", {})
    sim = mnav.Simulation(sc, seed=5)
    sim.run()
    assert Constant.made == 1  # agents 0 and 2 share one group; agent 1 is straight's
    seed, agents = Constant.last_reset
    assert agents == [0, 2] and isinstance(seed, int)
    m = sim.metrics()
    assert m.success_rate == 1.0


def test_errors_name_the_policy():
    sc = mnav.parse_scenario(ONE)
    mnav.register_policy("py-shape", lambda obs: np.zeros(3))
    with pytest.raises(ValueError, match=r"policy 'py-shape'.*shape \(1, 2\)"):
        mnav.run_episode(sc, policy="py-shape")
    # Numbers only: an array of None is not cast to NaN and accepted.
    mnav.register_policy("py-none", lambda obs: np.array([[None, None]], dtype=object))
    with pytest.raises(ValueError, match=r"policy 'py-none'.*shape \(1, 2\)"):
        mnav.run_episode(sc, policy="py-none")
    # What numpy cannot make an array of (a ragged list): the same error, not a crash.
    mnav.register_policy("py-ragged", lambda obs: [[0.1, 0.2], [0.3]])
    with pytest.raises(ValueError, match=r"policy 'py-ragged'.*shape \(1, 2\)"):
        mnav.run_episode(sc, policy="py-ragged")

    def boom(obs):
        raise RuntimeError("kaboom")
    mnav.register_policy("py-boom", boom)
    with pytest.raises(ValueError, match=r"policy 'py-boom'.*act\(\) raised RuntimeError: kaboom"):
        mnav.run_episode(sc, policy="py-boom")
    with pytest.raises(ValueError, match="already registered"):
        mnav.register_policy("py-boom", boom)
    with pytest.raises(ValueError, match="already registered"):
        mnav.register_policy("orca", boom)
    with pytest.raises(ValueError):
        mnav.register_policy("py-none", 3)
    with pytest.raises(ValueError):
        mnav.register_policy("bad:name", boom)
    assert any(p["name"] == "py-boom" for p in mnav.policies())
