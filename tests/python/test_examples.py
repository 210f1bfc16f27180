"""The Python examples run (briefly) and do what they say."""

import os
import subprocess
import sys

import pytest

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
