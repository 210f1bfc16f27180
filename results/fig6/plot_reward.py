"""The paper's Fig. 6 for our runs: the mean episode return of each network
over its second training stage (PPO on the paper's reward, the network
alone), deepmnavigate beside local-drl. That stage is every PPO stage of
the recipe: "ppo", then "ppo-self-guard" (the same PPO with the guard's own
labels), then deepmnavigate's "ppo-self-guard-crowd",
"ppo-self-guard-groups" and "ppo-self-guard-passages" (the same with crowds
and two-gap walls added to the scenes), "ppo-light-guard" (the guard's
labels weighted 0.3) and "ppo-self-guard-bottleneck" (the labels at 1.0
again, formations meeting at gaps added); a dotted line marks where one
gives way to the next.

    python3 results/fig6/plot_reward.py            # from the repository root

reads training/deepmnavigate-alone/log.csv and training/local-drl-alone/log.csv
(the rows of the stages in `--stage`, those seven by default) and writes results/fig6/reward.png and
results/fig6/reward.csv (per run: iteration in the stage, agent-steps in the
stage, the iteration's mean return and its moving average over `--window`
iterations). Both are written to a temporary file and renamed.
"""
import argparse
import csv
import os
import sys

RUNS = [("deepmnavigate", "training/deepmnavigate-alone/log.csv"),
        ("local-drl", "training/local-drl-alone/log.csv")]


def fail(message):
    """One line naming the file and field, exit status 2."""
    print(f"plot_reward.py: {message}", file=sys.stderr)
    sys.exit(2)


def stage_rows(path, stages):
    """(iteration in the stages, agent-steps in the stages, mean return,
    stage) rows."""
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] in stages]
    if not rows:
        return []
    out = []
    # agent_steps is cumulative over the run: count from the stage's start.
    with open(path, newline="") as f:
        every = list(csv.DictReader(f))
    first = int(rows[0]["iteration"])
    before = int(every[first - 1]["agent_steps"]) if first > 0 else 0
    for k, r in enumerate(rows):
        ret = float(r["mean_return"])
        if ret != ret:  # an iteration in which no episode ended
            continue
        out.append((k, int(r["agent_steps"]) - before, ret, r["stage"]))
    return out


def moving_average(xs, window):
    out, acc = [], 0.0
    for i, x in enumerate(xs):
        acc += x
        if i >= window:
            acc -= xs[i - window]
        out.append(acc / min(i + 1, window))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stage", default="ppo,ppo-self-guard,ppo-self-guard-crowd,ppo-self-guard-groups,"
                    "ppo-self-guard-passages,ppo-light-guard,ppo-self-guard-bottleneck",
                    help="stages, comma-separated")
    ap.add_argument("--window", type=int, default=20)
    ap.add_argument("--out", default="results/fig6")
    a = ap.parse_args()
    if a.window < 1:
        fail("--window must be >= 1")
    series = []
    for name, path in RUNS:
        if not os.path.exists(path):
            fail(f"{path}: not found (run from the repository root)")
        try:
            rows = stage_rows(path, a.stage.split(","))
        except KeyError as e:
            fail(f"{path}: no column {e}")
        except (ValueError, IndexError, TypeError) as e:
            fail(f"{path}: a row's iteration, agent_steps or mean_return is not a number ({e})")
        if not rows:
            fail(f"{path}: no iteration of the stages '{a.stage}'")
        series.append((name, rows, moving_average([r[2] for r in rows], a.window)))

    os.makedirs(a.out, exist_ok=True)
    csv_path = os.path.join(a.out, "reward.csv")
    with open(csv_path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["network", "stage_iteration", "stage_agent_steps", "mean_return", "moving_average"])
        for name, rows, ma in series:
            for (k, steps, ret, _), m in zip(rows, ma):
                w.writerow([name, k, steps, f"{ret:.4f}", f"{m:.4f}"])
    os.replace(csv_path + ".tmp", csv_path)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for (name, rows, ma), colour in zip(series, ("tab:red", "tab:blue")):
        x = [r[1] / 1e6 for r in rows]
        ax.plot(x, [r[2] for r in rows], color=colour, alpha=0.2, linewidth=0.8)
        ax.plot(x, ma, color=colour, linewidth=1.8,
                label=f"{name} ({len(rows)} iterations, {rows[-1][1] / 1e6:.2f} M agent-steps)")
        for prev, cur in zip(rows, rows[1:]):
            if cur[3] != prev[3]:  # the next stage starts
                ax.axvline(cur[1] / 1e6, color=colour, linestyle=":", linewidth=1.0)
    ax.set_xlabel("agent-steps in the PPO stages (millions; dotted: the next stage begins)")
    ax.set_ylabel(f"mean episode return ({a.window}-iteration average)")
    ax.set_title("Stage-2 reward, the network alone (paper Fig. 6)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(a.out, "reward.png")
    fig.savefig(png + ".tmp.png", dpi=120)
    os.replace(png + ".tmp.png", png)
    print(f"wrote {png} and {csv_path}")


if __name__ == "__main__":
    main()
