#!/usr/bin/python3
"""One line per train_agent run: steps reached, final score, best, training time, published score.

    scripts/summarize_runs.py RUN_DIR [...] [--json FILE]

The final score is train_agent's: the mean of the last five evaluations in curve.csv (D4RL-normalised).
The training time is curve.csv's wall_seconds at the last evaluation. A run resumed with a binary from
before wall time was kept across resumes restarts that column at each resume; those segments are summed
(each loses its time after its last evaluation). "published" is the paper's score at 1M steps on
D4RL's *-medium-v2 for the same algorithm and env (reference/offline_rl.md), for runs on *-medium data."""
import argparse
import csv
import json
import math
import os

# TD3+BC (Fujimoto & Gu 2021, Table 1) and IQL (Kostrikov et al. 2022, Table 1) on *-medium-v2.
PUBLISHED = {
    ("td3bc", "halfcheetah"): 48.3, ("td3bc", "hopper"): 59.3, ("td3bc", "walker2d"): 83.7,
    ("iql", "halfcheetah"): 47.4, ("iql", "hopper"): 66.3, ("iql", "walker2d"): 78.3,
}


def fail(message):
    raise SystemExit(f"summarize_runs: error: {message}")


def summarize(run):
    path = os.path.join(run, "curve.csv")
    if not os.path.exists(path):
        fail(f"{path}: no such file")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{path}: no evaluations yet")
    for name in ("step", "wall_seconds", "eval_normalized_mean"):
        if name not in rows[0]:
            fail(f"{path}: no column '{name}'")
    scores = [float(row["eval_normalized_mean"]) for row in rows]
    seconds, previous = 0.0, 0.0
    for row in rows:  # a drop in wall_seconds marks a resume that started counting again
        wall = float(row["wall_seconds"])
        if wall < previous:
            seconds += previous
        previous = wall
    seconds += previous
    best = max(range(len(rows)), key=lambda i: scores[i] if not math.isnan(scores[i]) else -math.inf)
    name = os.path.basename(os.path.abspath(run))
    parts = name.split("-")  # train_agent runs here are named <algo>-<env>-<data quality>-s<seed>
    published = PUBLISHED.get((parts[0], parts[1])) if len(parts) > 2 and parts[2] == "medium" else None
    last = [s for s in scores[-5:] if not math.isnan(s)]
    return {"run": name, "steps": int(float(rows[-1]["step"])), "evaluations": len(rows),
            "final_score": sum(last) / len(last) if last else math.nan,
            "best_score": scores[best], "best_step": int(float(rows[best]["step"])),
            "wall_seconds": seconds, "published": published}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="train_agent output directories (with curve.csv)")
    parser.add_argument("--json", help="also write the lines as a JSON list")
    args = parser.parse_args()
    lines = [summarize(run) for run in args.runs]
    print(f"{'run':34} {'steps':>8} {'last 5':>7} {'best (step)':>15} {'hours':>6} {'published':>9}")
    for line in lines:
        published = f"{line['published']:.1f}" if line["published"] is not None else "-"
        best = f"{line['best_score']:.1f} ({line['best_step'] // 1000}k)"
        print(f"{line['run']:34} {line['steps']:>8} {line['final_score']:>7.1f} {best:>15} "
              f"{line['wall_seconds'] / 3600:>6.2f} {published:>9}")
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(lines, f, indent=1)
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    main()
