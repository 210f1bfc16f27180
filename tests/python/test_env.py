"""The environments: the PettingZoo ParallelEnv contract (PettingZoo's own
parallel_api_test, parallel_seed_test and api_test), observations against independent oracles, the
reward, determinism, bad input, the batched interface."""

import math
import warnings

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test
from pettingzoo.utils.conversions import parallel_to_aec

import mnav


@pytest.mark.parametrize("family,agents,observation", [("circle", 8, "local-drl"), ("room", 5, "deepmnavigate"),
                                                         ("random", 6, "local-drl")])
def test_pettingzoo_parallel_api_test(family, agents, observation):
    env = mnav.parallel_env(family=family, agents=agents, seed=0, observation=observation)
    parallel_api_test(env, num_cycles=300)


def test_pettingzoo_parallel_seed_test():
    parallel_seed_test(lambda: mnav.parallel_env(family="circle", agents=6))
    parallel_seed_test(lambda: mnav.parallel_env(family="room", agents=4, observation="deepmnavigate"))


def test_pettingzoo_api_test_through_parallel_to_aec():
    with warnings.catch_warnings():
        # Dict observations draw two advisory warnings (not a NumPy array;
        # not a Box or Discrete space); anything else fails the test.
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message="Observation is not a NumPy array")
        warnings.filterwarnings("ignore", message="Observation space for each agent probably should be")
        api_test(parallel_to_aec(mnav.parallel_env(family="circle", agents=5, seed=2)), num_cycles=200)


def test_spaces_are_gymnasiums():
    env = mnav.parallel_env(family="circle", agents=3, observation="deepmnavigate")
    assert isinstance(env, pettingzoo.ParallelEnv)
    obs_space, act_space = env.observation_space("robot_0"), env.action_space("robot_0")
    assert isinstance(obs_space, gymnasium.spaces.Dict) and isinstance(act_space, gymnasium.spaces.Box)
    assert set(obs_space.spaces) == {"scan", "goal", "velocity", "map"}
    env.reset(seed=0)
    w = np.float32(env.scene.params(0).max_angular)
    assert act_space.dtype == np.float32 and list(act_space.low) == [0.0, -w]


def test_a_finished_robot_never_returns():
    env = mnav.parallel_env(family="circle", agents=8, seed=0)
    env.reset(seed=0)
    finished = set()
    while env.agents:  # random commands: the time limit ends it at the latest
        live = set(env.agents)
        _, _, term, trunc, _ = env.step({a: env.action_space(a).sample() for a in env.agents})
        assert not finished & set(env.agents)
        finished |= {a for a in live if term[a] or trunc[a]}
    assert finished == set(env.possible_agents) and env.scene.steps <= env.scene.time_limit / env.scene.dt + 1


def test_parallel_env_contract_to_the_end_with_an_expert():
    env = mnav.parallel_env(family="room", agents=5, seed=1)
    env.reset(seed=1)
    n = 0
    while env.agents:
        _, _, term, trunc, infos = env.step(env.expert_actions("nh-orca"))
        n += 1
    assert n == env.scene.steps
    with pytest.raises(ValueError, match="reset"):
        env.step({})


def test_truncation_at_the_time_limit():
    sc = mnav.Scenario("short", config=mnav.SceneConfig(time_limit=1.0))
    sc.add_agent((0.0, 0.0), (5.0, 0.0))
    env = mnav.parallel_env(scenario=sc)
    env.reset()
    for k in range(10):
        _, _, term, trunc, infos = env.step({"robot_0": (0.5, 0.0)})
    assert trunc == {"robot_0": True} and term == {"robot_0": False}
    assert infos["robot_0"]["status"] == "stuck" and env.agents == []


def test_expert_rollout_reproduces_the_policy_run():
    env = mnav.parallel_env(family="random", agents=10, seed=4)
    env.reset(seed=4)
    while env.agents:
        env.step(env.expert_actions("nh-orca"))
    ours = mnav.compute_metrics(env.scene).to_dict()
    ref = mnav.run_episode(mnav.generate_scenario("random", 10, 4), policy="nh-orca").to_dict()
    assert ours == ref and ref["success_rate"] > 0.5


def test_determinism_same_seed_same_observations():
    def rollout(seed):
        env = mnav.parallel_env(family="random", agents=10, seed=seed)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(7)
        out = [obs["robot_3"]["scan"].copy()]
        for _ in range(30):
            if not env.agents:
                break
            acts = {a: np.array([rng.uniform(0, 1), rng.uniform(-1, 1)], np.float32) for a in env.agents}
            obs, rew, *_ = env.step(acts)
            out.append(np.concatenate([obs[a]["scan"].ravel() for a in sorted(obs)]))
            out.append(np.array([rew[a] for a in sorted(rew)]))
        return out

    a, b, c = rollout(3), rollout(3), rollout(4)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and len(a) == len(b)
    assert not np.array_equal(a[0], c[0])


def test_reset_without_seed_continues_the_episode_sequence():
    env = mnav.parallel_env(family="random", agents=6, seed=10)
    first = env.reset()[0]["robot_0"]["goal"].copy()
    second = env.reset()[0]["robot_0"]["goal"].copy()
    again = env.reset(seed=10)[0]["robot_0"]["goal"].copy()
    assert np.array_equal(first, again) and not np.array_equal(first, second)


def test_observation_against_brute_force_rays_and_geometry():
    """The newest scan frame equals ray casts through Scene.ray_cast (another
    code path: exact disc and edge intersection), the goal entries the
    distance and bearing computed here."""
    sc = mnav.generate_scenario("room", 8, seed=2)
    env = mnav.parallel_env(scenario=sc)
    obs, _ = env.reset()
    e = env.environment
    fov, beams, rng = e.laser_fov, e.beams, e.laser_range
    p = env.scene.positions()
    st = e.state()
    theta, gx, gy = st["theta"].copy(), st["goal_x"].copy(), st["goal_y"].copy()
    del st
    for i in (0, 5):
        a = f"robot_{i}"
        scan = obs[a]["scan"]
        assert scan.shape == (3, beams)
        for k in range(0, beams, 37):
            ang = theta[i] - fov / 2 + k * fov / (beams - 1)
            kind, _, dist = env.scene.ray_cast(tuple(p[i]), (math.cos(ang), math.sin(ang)), rng, exclude=i)
            assert scan[-1, k] == pytest.approx(min(dist, rng) / rng, abs=1e-6), (i, k)
        # At the first step every frame is the current one.
        assert np.array_equal(scan[0], scan[-1])
        d = math.hypot(gx[i] - p[i, 0], gy[i] - p[i, 1])
        bearing = math.atan2(gy[i] - p[i, 1], gx[i] - p[i, 0]) - theta[i]
        bearing = math.atan2(math.sin(bearing), math.cos(bearing))
        assert obs[a]["goal"][0] == pytest.approx(d, rel=1e-6)
        assert obs[a]["goal"][1] == pytest.approx(bearing, abs=1e-5)
        assert np.array_equal(obs[a]["velocity"], np.zeros(2, np.float32))


def test_frames_shift_oldest_first():
    env = mnav.parallel_env(family="room", agents=5, seed=0)
    obs0, _ = env.reset()
    obs1, *_ = env.step({a: (1.0, 0.5) for a in env.agents})
    obs2, *_ = env.step({a: (1.0, 0.5) for a in env.agents})
    assert (obs0["robot_2"]["scan"] < 1).any()  # something in sight, so the frames differ
    s0, s1, s2 = (o["robot_2"]["scan"] for o in (obs0, obs1, obs2))
    assert np.array_equal(s2[0], s0[-1]) and np.array_equal(s2[1], s1[-1])
    assert obs2["robot_2"]["velocity"][0] == pytest.approx(1.0)
    assert obs2["robot_2"]["velocity"][1] == pytest.approx(0.5)
    # Observations of past steps are not overwritten (fresh arrays each step).
    assert np.array_equal(obs0["robot_2"]["scan"][0], s0[-1]) and not np.array_equal(s1, s2)


def test_reward_is_the_papers():
    """Approaching 2.5 x progress, smoothness -0.1|w| beyond 0.7 rad/s,
    arrival +15, collision -15 (eq. 2-5), computed here from positions."""
    sc = mnav.Scenario("pair")
    sc.add_agent((0.0, 0.0), (0.5, 0.0))  # arrives
    sc.add_agent((0.0, 2.0), (0.0, 5.0), theta=0.0)  # drives on, turning
    sc.add_agent((3.0, 0.0), (6.0, 0.0))  # drives into the wall
    sc.add_obstacle([(3.3, -1), (4, -1), (4, 1), (3.3, 1)])
    env = mnav.parallel_env(scenario=sc)
    env.reset()
    got = {"arrived": [], "moving": [], "hit": []}
    prev = env.scene.positions().copy()
    goals = np.array([(0.5, 0.0), (0.0, 5.0), (6.0, 0.0)])
    for _ in range(12):
        if not env.agents:
            break
        acts = {"robot_0": (1.0, 0.0), "robot_1": (0.5, 0.9), "robot_2": (1.0, 0.0)}
        _, rew, term, _, infos = env.step({a: acts[a] for a in env.agents})
        now = env.scene.positions()
        for a, r in rew.items():
            i = int(a.split("_")[1])
            if infos[a]["status"] == "arrived":
                assert r == pytest.approx(15.0)
            elif infos[a]["status"] == "collided":
                assert r == pytest.approx(-15.0)
            else:
                progress = np.linalg.norm(goals[i] - prev[i]) - np.linalg.norm(goals[i] - now[i])
                smooth = -0.1 * 0.9 if i == 1 else 0.0
                assert r == pytest.approx(2.5 * progress + smooth, abs=1e-5)
            got[["arrived", "moving", "hit"][i]].append(infos[a]["status"])
        prev = now.copy()
    assert got["arrived"][-1] == "arrived" and got["hit"][-1] == "collided"
    custom = mnav.parallel_env(scenario=sc, reward={"arrival": 1.0, "approaching": 0.0, "smooth": 0.0})
    custom.reset()
    _, rew, *_ = custom.step({"robot_0": (1.0, 0.0), "robot_1": (0.5, 0.9), "robot_2": (1.0, 0.0)})
    assert rew["robot_1"] == 0.0


def test_bad_arguments_raise_value_error():
    with pytest.raises(ValueError, match="family"):
        mnav.parallel_env(family="nope", agents=4)
    with pytest.raises(ValueError, match="exactly one"):
        mnav.parallel_env()
    with pytest.raises(ValueError, match="agents"):
        mnav.parallel_env(family="circle", agents=-3)
    with pytest.raises(ValueError, match="seed"):
        mnav.parallel_env(family="circle", agents=4, seed=-1)
    with pytest.raises(ValueError, match="render_mode"):
        mnav.parallel_env(family="circle", agents=4, render_mode="human")
    with pytest.raises(ValueError, match="reward.bogus"):
        mnav.parallel_env(family="circle", agents=4, reward={"bogus": 1})
    with pytest.raises(ValueError, match="network|observation"):
        mnav.parallel_env(family="circle", agents=4, observation="orca")
    with pytest.raises(ValueError, match="nope.yaml"):
        mnav.parallel_env(scenario="/nonexistent/nope.yaml")
    env = mnav.parallel_env(family="circle", agents=4)
    with pytest.raises(ValueError, match="reset"):
        env.step({})
    env.reset()
    with pytest.raises(ValueError, match="unknown agent"):
        env.step({"robot_9": (0, 0)})
    with pytest.raises(ValueError, match="2 values"):
        env.step({"robot_0": (0, 0, 0)})


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_actions_are_refused_and_change_nothing(bad):
    env = mnav.parallel_env(family="circle", agents=4, seed=0)
    env.reset()
    h = env.scene.state_hash()
    with pytest.raises(ValueError, match=r"robot_1.*not a finite"):
        env.step({"robot_0": (1.0, 0.0), "robot_1": (bad, 0.0)})
    assert env.scene.state_hash() == h and env.scene.steps == 0
    raw = mnav.Environment()
    raw.reset(mnav.generate_scenario("circle", 4, 0))
    with pytest.raises(ValueError, match=r"actions\[2\]"):
        a = np.zeros((4, 2))
        a[2, 1] = bad
        raw.step(a, np.zeros(4, np.float32))
    with pytest.raises(ValueError, match="rewards"):
        raw.step(np.zeros((4, 2)), np.zeros(4, np.float64))  # not float32: the rewards would be lost


def test_deepmnavigate_observation_has_the_map():
    env = mnav.parallel_env(family="circle", agents=6, observation="deepmnavigate")
    obs, _ = env.reset()
    e = env.environment
    m = obs["robot_0"]["map"]
    assert m.shape == (e.map_channels, e.map_cells, e.map_cells) and e.map_cells > 0
    assert env.observation_space("robot_0").contains(obs["robot_0"])
    vals = set(np.unique(m[0]).tolist())
    assert vals <= {0.0, 1.0, 2.0, 3.0, 4.0} and 1.0 in vals  # the robot itself is on its map


def test_render_rgb_array():
    env = mnav.parallel_env(family="room", agents=5, render_mode="rgb_array", render_size=(160, 120))
    env.reset()
    img = env.render()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert mnav.parallel_env(family="room", agents=5).render() is None


def test_batch_env_rows_and_autoreset():
    b = mnav.BatchEnv(num_envs=3, family="circle", agents=4, seed=0)
    obs, info = b.reset()
    assert obs["scan"].shape == (12, 3, 512) and obs["goal"].shape == (12, 2)
    assert obs["scan"].base is None  # written by C++ into a fresh array: no intermediate copy
    assert info["active"].all() and list(b.scene_of) == [0] * 4 + [1] * 4 + [2] * 4
    # Scene 1's rows equal a ParallelEnv on the same scenario seed.
    single = mnav.parallel_env(family="circle", agents=4, seed=1)
    sobs, _ = single.reset()
    assert np.array_equal(obs["scan"][4], sobs["robot_0"]["scan"])
    done_scenes = 0
    for _ in range(200):
        acts = np.concatenate([e.expert_actions("orca") for e in b.environments])
        obs, rew, term, trunc, info = b.step(acts)
        assert rew.dtype == np.float32 and rew.shape == (12,)
        done_scenes += int(info["reset"].sum())
    assert done_scenes >= 3  # every scene finished at least once and was started again
    with pytest.raises(ValueError, match="shape"):
        b.step(np.zeros((5, 2)))
    bad = np.zeros((12, 2))
    bad[7, 0] = np.nan
    with pytest.raises(ValueError, match=r"actions\[7\]"):
        b.step(bad)


def test_every_kind_of_command_is_read_the_same():
    """float32/float64 arrays, tuples, lists, ints, numpy scalars, 2x1 arrays: one command each."""
    forms = [np.array([0.5, 0.25], np.float32), np.array([0.5, 0.25]), (0.5, 0.25), [0.5, 0.25],
             np.array([[0.5], [0.25]]), (np.float32(0.5), np.float64(0.25)), np.array([0.5, 0.25], np.float16)]
    hashes = set()
    for f in forms:
        env = mnav.parallel_env(family="circle", agents=4, seed=0)
        env.reset()
        env.step({a: f for a in env.agents})
        hashes.add(env.scene.state_hash())
    assert len(hashes) == 1
    env = mnav.parallel_env(family="circle", agents=4, seed=0)
    env.reset()
    env.step({"robot_0": (1, 0), "robot_1": np.array([1, 0])})  # integers
    with pytest.raises(ValueError, match=r"robot_2.*numbers"):
        env.step({"robot_2": ("a", "b")})


def test_raw_memory_with_a_map_needs_the_maps_array():
    e = mnav.Environment("deepmnavigate")
    sc = mnav.generate_scenario("circle", 4, 0)
    with pytest.raises(ValueError, match="maps"):
        e.reset(sc, np.empty((4, e.vec_size), np.float32))
    e.reset(sc, np.empty((4, e.vec_size), np.float32), np.empty((4, e.map_size), np.float32))


def test_spaces_follow_each_episodes_robots_and_stay_the_same_objects():
    env = mnav.parallel_env(family="hallway", agents=6, seed=0)
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        for i, a in enumerate(env.possible_agents):
            p = env.scene.params(i)
            assert env.action_space(a).high[0] == pytest.approx(p.max_speed)
            assert env.action_space(a).high[1] == pytest.approx(p.max_angular)
    fixed = mnav.parallel_env(scenario=mnav.generate_scenario("room", 5, 0))
    before = fixed.action_space("robot_0"), fixed.observation_space("robot_0")
    fixed.reset()
    fixed.reset()
    assert (fixed.action_space("robot_0"), fixed.observation_space("robot_0")) == before
    assert fixed.action_space("robot_0") is before[0]


def test_holonomic_robots_observations_lie_in_their_space():
    sc = mnav.Scenario("holo")
    p = mnav.AgentParams(kinematics=mnav.Kinematics.HOLONOMIC)
    sc.add_agent((0.0, 0.0), (3.0, 0.0), params=p)
    sc.add_agent((0.0, 2.0), (3.0, 2.0), params=p)
    env = mnav.parallel_env(scenario=sc)
    obs, _ = env.reset()
    for _ in range(5):
        obs, *_ = env.step({"robot_0": (0.0, 1.0), "robot_1": (1.0, 0.0)})
        for a in obs:
            assert env.observation_space(a).contains(obs[a]), (a, obs[a]["velocity"])


def test_a_refused_reset_changes_nothing():
    env = mnav.parallel_env(family="circle", agents=4, seed=0)
    env.reset()
    views = env.environment.state()
    with pytest.raises(ValueError, match="views"):
        env.reset(options={"scenario": mnav.generate_scenario("room", 8, 0)})
    assert env.possible_agents == [f"robot_{i}" for i in range(4)] and len(env.agents) == 4
    del views
    env.step({a: (0.5, 0.0) for a in env.agents})  # still the 4-robot episode


def test_byte_order_and_strings_in_actions():
    def hash_after(cmd):
        env = mnav.parallel_env(family="circle", agents=4, seed=0)
        env.reset()
        env.step({"robot_0": cmd})
        return env.scene.state_hash()
    native = hash_after(np.array([0.5, 0.1]))
    assert hash_after(np.array([0.5, 0.1], dtype=">f8")) == native
    assert hash_after(np.array([0.5, 0.1], dtype=">f4")) == hash_after(np.array([0.5, 0.1], np.float32))
    env = mnav.parallel_env(family="circle", agents=4, seed=0)
    env.reset()
    for bad in (np.array(["1", "2"]), ("1", "2"), (10 ** 400, 0), object()):
        with pytest.raises(ValueError, match="robot_0"):
            env.step({"robot_0": bad})


def test_seeds_wrap_and_render_size_is_checked():
    env = mnav.parallel_env(family="circle", agents=4, seed=2 ** 64 - 1)
    a = env.reset()[0]["robot_0"]["goal"].copy()
    b = env.reset()[0]["robot_0"]["goal"].copy()  # episode seed 2^64 wraps to 0
    assert np.array_equal(b, mnav.parallel_env(family="circle", agents=4, seed=0).reset()[0]["robot_0"]["goal"])
    del a
    with pytest.raises(ValueError, match="render_size"):
        mnav.parallel_env(family="circle", agents=4, render_size=(5, 5))
    with pytest.raises(ValueError, match="agents"):
        mnav.parallel_env(family="circle", agents=10 ** 12)


def test_batch_env_reset_continues_and_gives_final_observations():
    b = mnav.BatchEnv(num_envs=2, family="random", agents=4, seed=0)
    g0 = b.reset()[0]["goal"].copy()
    g1 = b.reset()[0]["goal"].copy()
    assert not np.array_equal(g0, g1)
    assert np.array_equal(b.reset(seed=0)[0]["goal"], g0)
    sc = mnav.Scenario("short", config=mnav.SceneConfig(time_limit=0.5))
    sc.add_agent((0.0, 0.0), (5.0, 0.0))
    b = mnav.BatchEnv(num_envs=1, scenario=sc)
    b.reset()
    last = None
    for _ in range(5):
        obs, rew, term, trunc, info = b.step(np.array([[1.0, 0.0]]))
        if info["reset"].any():
            break
        last = obs
    assert trunc[0] and list(info["final_rows"]) == [0]
    # The final observation is one step on from the last one returned; the new episode starts afresh.
    assert info["final_observation"]["goal"][0, 0] == pytest.approx(last["goal"][0, 0] - 0.1, abs=1e-5)
    assert obs["goal"][0, 0] == pytest.approx(5.0)


def test_experts_are_limited_per_episode():
    env = mnav.Environment()
    env.reset(mnav.generate_scenario("circle", 4, 0))
    for k in range(16):
        env.expert_actions("orca", {"time_horizon": 1 + k})
    with pytest.raises(ValueError, match="16 different experts"):
        env.expert_actions("orca", {"time_horizon": 100})
    env.expert_actions("orca", {"time_horizon": 1})  # one already kept is fine
