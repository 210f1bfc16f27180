"""The single-robot Gymnasium environment (mnav.gym_env, mnav/Navigate-v0):
Gymnasium's own env checker, the vector wrappers, rendering, and the episode
against the policy's own run as the oracle."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mnav


def test_registered_and_made_by_id():
    assert mnav.gym_env.__module__ == "mnav.gym_env"
    env = gymnasium.make("mnav/Navigate-v0", family="room", agents=4, others="nh-orca")
    obs, info = env.reset(seed=1)
    assert info == {"status": "active"} and env.observation_space.contains(obs)
    env.close()


@pytest.mark.parametrize("others,observation", [("orca", "local-drl"), ("local-drl", "deepmnavigate"),
                                                ("deepmnavigate", "local-drl")])
def test_gymnasium_env_checker(others, observation):
    env = mnav.gym_env(family="circle", agents=5, others=others, observation=observation)
    with pytest.warns(UserWarning, match="maximum value is infinity"):
        # The goal distance is unbounded above; nothing else may warn.
        # Rendering is left to test_render_rgb_array_shows_the_scene: this
        # environment is made without a render mode.
        check_env(env, skip_render_check=True)


def test_learner_driven_by_the_same_policy_is_the_policys_own_run():
    # With the learning robot commanded by the policy that drives the others,
    # the episode is the policy's own run (mnav.run_episode), bit for bit.
    env = mnav.gym_env(family="random", agents=8, others="nh-orca", learner=3, seed=5)
    env.reset(seed=5)
    done = False
    while not done:
        a = env.environment.expert_actions("nh-orca")[3]
        _, _, term, trunc, info = env.step(a)
        done = term or trunc
    assert info["status"] in ("arrived", "collided", "stuck")
    # Let the others finish as the policy would.
    while not env.scene.done:
        env.environment.step(env.environment.expert_actions("nh-orca"), np.zeros(8, np.float32))
    ours = mnav.compute_metrics(env.scene).to_dict()
    ref = mnav.run_episode(mnav.generate_scenario("random", 8, 5), policy="nh-orca").to_dict()
    assert ours == ref


def test_same_seed_same_episode_and_seed_sequence():
    def rollout(env, seed):
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs["scan"].copy()]
        for _ in range(60):
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            out.append(obs["scan"].copy())
            out.append(np.float32(r))
            if term or trunc:
                break
        return out

    a = rollout(mnav.gym_env(agents=6, others="local-drl"), 7)
    b = rollout(mnav.gym_env(agents=6, others="local-drl"), 7)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and len(a) == len(b)
    env = mnav.gym_env(agents=6, seed=11)
    first, _ = env.reset()
    second, _ = env.reset()
    again, _ = mnav.gym_env(agents=6).reset(seed=12)
    assert np.array_equal(second["scan"], again["scan"]) and not np.array_equal(first["goal"], second["goal"])


def test_terminated_on_arrival_or_collision_and_reward_is_the_learners():
    env = mnav.gym_env(family="circle", agents=4, others="orca", seed=0)
    env.reset(seed=0)
    # Straight at the centre, where the others cross: a collision, or an arrival.
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        total += r
        steps += 1
        if term or trunc:
            break
    assert (info["status"] in ("arrived", "collided")) == term
    if info["status"] == "collided":
        assert r <= -15.0 + 2.5  # the paper's collision penalty, plus at most one approach term
    with pytest.raises(ValueError, match="reset"):
        env.step(np.zeros(2))


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="others|policy"):
        mnav.gym_env(others="no-such-policy")
    with pytest.raises(ValueError, match="learner"):
        mnav.gym_env(agents=4, learner=4)
    env = mnav.gym_env(agents=4)
    with pytest.raises(ValueError, match="reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="2 values"):
        env.step(np.zeros(3))


def test_vector_envs_sync_and_async_agree():
    def make(i):
        return lambda: mnav.gym_env(family="circle", agents=5, others="orca", seed=100 + i)

    sync = gymnasium.vector.SyncVectorEnv([make(i) for i in range(3)])
    asyn = gymnasium.vector.AsyncVectorEnv([make(i) for i in range(3)])
    try:
        o1, _ = sync.reset(seed=[1, 2, 3])
        o2, _ = asyn.reset(seed=[1, 2, 3])
        assert np.array_equal(o1["scan"], o2["scan"]) and o1["scan"].shape == (3, 3, 512)
        rng = np.random.default_rng(0)
        for _ in range(40):
            act = rng.uniform([0, -1], [1, 1], (3, 2)).astype(np.float32)
            r1 = sync.step(act)
            r2 = asyn.step(act)
            assert np.array_equal(r1[0]["goal"], r2[0]["goal"]) and np.array_equal(r1[1], r2[1])
            assert np.array_equal(r1[2], r2[2]) and np.array_equal(r1[3], r2[3])
    finally:
        sync.close()
        asyn.close()


def test_render_rgb_array_shows_the_scene():
    env = mnav.gym_env(agents=4, render_mode="rgb_array", render_size=(200, 160))
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (160, 200, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 2  # not a blank frame
    assert mnav.gym_env(agents=4).render() is None
