"""benchmarks/python/peers_vmas.py runs (at a smoke size) and both simulators
move their robots toward their goals with nobody stopped."""

import os
import re
import subprocess
import sys

import pytest

SCRIPT = os.path.join(os.environ.get("MNAV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "benchmarks", "python", "peers_vmas.py")


def test_peers_vmas_smoke():
    pytest.importorskip("vmas", reason="vmas (./dev setup installs it)")
    out = subprocess.run([sys.executable, SCRIPT, "--agents", "10", "--batches", "1,2", "--steps", "5",
                          "--repeats", "1", "--check"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    moved = re.findall(r"^(mnav|VMAS) +N=10 .*?mean distance to goal +([0-9.]+) -> +([0-9.]+) m", out.stdout, re.M)
    assert {m[0] for m in moved} == {"mnav", "VMAS"} and len(moved) == 4, out.stdout
    for _, before, after in moved:
        assert float(after) < float(before) - 1.0  # 15 steps at ~1 m/s
    assert "robots stopped: 0" in out.stdout
