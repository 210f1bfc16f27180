"""results/fig6/plot_reward.py: the reward curve's numbers against a log
written by hand, and its one-line answers (exit 2) to bad input."""
import csv
import os
import subprocess
import sys

import pytest

SRC = os.environ.get("MNAV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SRC, "results", "fig6", "plot_reward.py")
HEADER = ("iteration,stage,agent_steps,agent_steps_per_s,mean_return,success_rate,collision_rate,episodes,"
          "policy_loss,value_loss,entropy,approx_kl,seconds,imitation_loss")


def write_log(root, run, rows):
    d = os.path.join(root, "training", run)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "log.csv"), "w") as f:
        f.write(HEADER + "\n")
        for it, stage, steps, ret in rows:
            f.write(f"{it},{stage},{steps},100,{ret},0.5,0.1,10,0,0,0,0,1,0\n")


# Two imitation iterations, then three of "ppo" and two of "ppo-self-guard";
# one PPO iteration ended no episode (nan).
ROWS = [(0, "imitate", 100, 1.0), (1, "imitate", 250, 2.0),
        (2, "ppo", 400, 4.0), (3, "ppo", 600, "nan"), (4, "ppo", 700, 8.0),
        (5, "ppo-self-guard", 900, 10.0), (6, "ppo-self-guard", 1000, 6.0)]


def run(root, *args):
    return subprocess.run([sys.executable, SCRIPT, "--out", os.path.join(root, "out"), *args], cwd=root,
                          capture_output=True, text=True)


def test_curve_over_both_ppo_stages(tmp_path):
    root = str(tmp_path)
    write_log(root, "deepmnavigate-alone", ROWS)
    write_log(root, "local-drl-alone", ROWS[:4])
    r = run(root, "--window", "2")
    assert r.returncode == 0, r.stderr
    with open(os.path.join(root, "out", "reward.csv")) as f:
        got = [row for row in csv.DictReader(f)]
    dmn = [(int(x["stage_iteration"]), int(x["stage_agent_steps"]), float(x["mean_return"]),
            float(x["moving_average"])) for x in got if x["network"] == "deepmnavigate"]
    # Agent-steps count from the end of the imitation (250); the nan row is
    # left out; the average is over the last two kept returns.
    assert dmn == [(0, 150, 4.0, 4.0), (2, 450, 8.0, 6.0), (3, 650, 10.0, 9.0), (4, 750, 6.0, 8.0)]
    ldrl = [x for x in got if x["network"] == "local-drl"]
    assert [int(x["stage_agent_steps"]) for x in ldrl] == [150]
    assert os.path.getsize(os.path.join(root, "out", "reward.png")) > 0
    assert not [n for n in os.listdir(os.path.join(root, "out")) if ".tmp" in n]


@pytest.mark.parametrize("case", ["missing", "not_a_number", "window", "no_stage"])
def test_bad_input_is_one_line_and_exit_2(tmp_path, case):
    root = str(tmp_path)
    write_log(root, "deepmnavigate-alone", ROWS)
    args = []
    if case == "missing":
        pass  # no local-drl log
    else:
        write_log(root, "local-drl-alone", ROWS)
    if case == "not_a_number":
        write_log(root, "local-drl-alone", ROWS[:2] + [(2, "ppo", "many", 4.0)])
    if case == "window":
        args = ["--window", "0"]
    if case == "no_stage":
        args = ["--stage", "finetune"]
    r = run(root, *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("plot_reward.py: "), r.stderr
    if case in ("missing", "not_a_number"):
        assert "local-drl-alone/log.csv" in lines[0]
    assert not os.path.exists(os.path.join(root, "out", "reward.csv"))
