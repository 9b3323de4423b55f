#!/usr/bin/env python3
"""The numbers the README's Experiments section quotes, from a committed quick-preset results folder (its
report/report.json and shards/seed*/results.csv): the TD3+BC / IQL table at 2 dims / rate 0.7 (mean ± std, the row's
best in bold), every percent of the oracle with its interval, the Spearman correlation of RMSE and score across the
imputers, the Fig. 7 RMSE order per rate, the lowest hopper seed and the ROS dataset's scores.
    scripts/experiment_numbers.py docs/results/quick-5seeds"""
import collections
import csv
import glob
import json
import sys

import numpy as np
from scipy.stats import spearmanr

METHODS = ["oracle", "zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "discard"]
DATASETS = ["halfcheetah-medium", "walker2d-medium", "hopper-medium"]


def short_name(label):
    """'hopper-medium (200,000 rows)' -> 'hopper-medium'; the ROS recording and its twin keep a mark"""
    return label.split(" (")[0] + (" ROS" if "rosbag" in label else "") + (" twin" if "53,024" in label else "")


def table(aggregates):
    for agent in ["td3bc", "iql"]:
        for dataset in DATASETS:
            row = {m: aggregates[(agent, dataset, m)] for m in METHODS if (agent, dataset, m) in aggregates}
            best = max(row, key=lambda m: row[m]["mean"])
            cells = [(f"**{row[m]['mean']:.1f} ± {row[m]['std']:.1f}**" if m == best else
                      f"{row[m]['mean']:.1f} ± {row[m]['std']:.1f}") if m in row else "" for m in METHODS]
            print(agent, dataset, " | ".join(cells))


def percents(aggregates):
    for (agent, dataset, method), a in sorted(aggregates.items()):
        if a["percent_of_oracle"] is not None:
            low, high = a["percent_of_oracle_ci95"]
            print(f"{agent} {dataset} {method}: {a['percent_of_oracle']:.0f}% [{low:.0f}, {high:.0f}] n={a['n']} "
                  f"seeds={[round(x, 1) for x in a['scores']]}")


def rmse_and_score(rows):
    for env in ["halfcheetah", "walker2d", "hopper"]:
        per_method = collections.defaultdict(lambda: ([], []))
        for r in rows:
            if r["env"] == env and r["grid"] == "fig8" and r["rmse"] and r["final_score"]:
                per_method[r["method"]][0].append(float(r["rmse"]))
                per_method[r["method"]][1].append(float(r["final_score"]))
        methods = sorted(per_method)
        rho, p = spearmanr([np.mean(per_method[m][0]) for m in methods], [np.mean(per_method[m][1]) for m in methods])
        print(f"TD3+BC {env}: Spearman rho {rho:.2f} (p = {p:.3f}) over {len(methods)} imputers; RMSE",
              {m: round(float(np.mean(per_method[m][0])), 3) for m in methods})


def rmse_order(rows):
    for env in ["halfcheetah", "walker2d", "hopper"]:
        for rate in ["0.1", "0.3", "0.5", "0.7", "0.9"]:
            per_method = collections.defaultdict(list)
            for r in rows:
                if r["grid"] == "fig7" and r["env"] == env and r["rate"] == rate and r["rmse"]:
                    per_method[r["method"]].append(float(r["rmse"]))
            order = sorted(per_method, key=lambda m: np.mean(per_method[m]))
            print(env, rate, " < ".join(f"{m}:{np.mean(per_method[m]):.3f}" for m in order))


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "docs/results/quick-5seeds"
    with open(f"{folder}/report/report.json") as f:
        report = json.load(f)
    aggregates = {(a["agent"], short_name(a["dataset"]), a["method"]): a for a in report["aggregates"]}
    rows = []
    for path in sorted(glob.glob(f"{folder}/shards/seed*/results.csv")):
        with open(path, newline="") as f:
            rows += [r for r in csv.DictReader(f) if r["dataset_size"] in ("200000", "50000")]
    table(aggregates)
    print()
    percents(aggregates)
    print()
    rmse_and_score(rows)
    rmse_order(rows)
    hopper = [float(r["final_score"]) for r in rows if r["env"] == "hopper" and r["grid"] == "fig8" and
              r["final_score"] and r["method"] not in ("mean", "hold_last")]
    print("hopper's lowest seed score (all but Mean and hold-last):", min(hopper))
    for key, a in aggregates.items():
        if key[1].endswith(("ROS", "twin")):
            print(key, f"{a['mean']:.2f} ± {a['std']:.2f} (n={a['n']})")


if __name__ == "__main__":
    main()
