"""The Python examples run (briefly) and do what they say."""

import math
import os
import subprocess
import sys

import pytest

import mnav

EXAMPLES = os.path.join(os.environ.get("MNAV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                        "examples", "python")


def run(script, *args, timeout=600):
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args], capture_output=True, text=True,
                       timeout=timeout)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_random_rollout():
    out = run("random_rollout.py", "--agents", "8", "--steps", "200")
    assert out.startswith("random: ")


def test_expert_rollout_is_the_policys_own_run():
    out = run("expert_rollout.py", "--family", "room", "--agents", "5")
    assert "same as mnav.run_episode: True" in out


def test_shipped_local_drl_in_pytorch_equals_the_plugin():
    pytest.importorskip("torch", reason="python3-torch (./dev setup installs it)")
    out = run("shipped_weights.py", "--agents", "10", "--steps", "15")
    assert "largest difference" in out


def test_ppo_trains_local_drl_for_a_few_iterations(tmp_path):
    pytest.importorskip("torch", reason="python3-torch (./dev setup installs it)")
    out = run("ppo_local_drl.py", "--iterations", "2", "--horizon", "48", "--agents", "4", "--out", str(tmp_path))
    assert out.count("iteration ") == 2
    import torch
    saved = torch.load(os.path.join(tmp_path, "model.pth"))
    fresh = __import__("mnav.nets", fromlist=["LocalDrl"]).LocalDrl(3, 512)
    fresh.load_state_dict(saved["state_dict"])  # the trained network has the plugin's shape
    log = open(os.path.join(tmp_path, "log.csv")).read().splitlines()
    assert log[0].startswith("iteration,") and len(log) == 3


def test_stable_baselines3_ppo_trains_on_the_gymnasium_env(tmp_path):
    pytest.importorskip("stable_baselines3", reason="stable-baselines3 (./dev setup installs it)")
    out = run("sb3_navigate.py", "--timesteps", "1024", "--n-steps", "128", "--envs", "2", "--agents", "3",
              "--max-steps", "100", "--out", str(tmp_path))
    assert out.startswith("episodes ")
    rows = open(os.path.join(tmp_path, "curve.csv")).read().splitlines()
    assert rows[0] == "timesteps,return,length,status" and len(rows) >= 1 + 1024 // 100
    for row in rows[1:]:
        t, ret, length, status = row.split(",")
        assert 0 < int(t) <= 1024 + 256 and math.isfinite(float(ret)) and int(length) >= 1
        assert status in ("arrived", "collided", "stuck", "time_limit") and int(length) <= 100
    from stable_baselines3 import PPO
    model = PPO.load(os.path.join(tmp_path, "model.zip"), device="cpu")
    env = mnav.gym_env(family="circle", agents=3, others="orca")
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.shape == action.shape
