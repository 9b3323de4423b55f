#!/usr/bin/env python3
"""The numbers the README's Experiments section quotes, from a committed quick-preset results folder (its
report/report.json and shards/seed*/results.csv): the TD3+BC / IQL table at 2 dims / rate 0.7 (mean ± std, the row's
best in bold), every percent of the oracle with its interval, the Spearman correlation of RMSE and score across the
imputers, percent of the oracle along the training (report/curves.csv), the Fig. 7 RMSE order per rate, the lowest
hopper seed and the ROS dataset's scores, and the verdict on each of the paper's claims by the rules in CLAIMS. Works
on any such folder (quick-5seeds, converged); a section with nothing to read in the folder prints nothing.
    scripts/experiment_numbers.py docs/results/quick-5seeds
    scripts/experiment_numbers.py docs/results/converged"""
import collections
import csv
import glob
import itertools
import json
import math
import os
import sys

import numpy as np
from scipy.stats import t as student_t

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # also when a test loads this file by its path
import report_stats  # noqa: E402

METHODS = ["oracle", "zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "discard"]
PAPER_IMPUTERS = ["zero", "mean", "mice", "knn", "corimp"]
MIN_SEEDS = 3  # below this a percentile bootstrap over seeds is the seeds' range, not an interval: no verdict
# The paper's claims, each judged on percent of the oracle against a line: supported when the 95% bootstrap interval
# (IQM, over seeds) and the 95% Welch t interval of method - line x oracle are wholly on the claim's side,
# contradicted when both are wholly on the other, else unsettled.
CLAIMS = {
    "zero": ("zero-fill costs most of the score", ["zero"], 50.0, "below"),
    "near": ("CORIMP is near the oracle (the paper: 84-93% on halfcheetah / walker2d)", ["corimp"], 80.0, "above"),
    "collapse": ("hopper collapses with every imputer (the paper: ~10 of 57)", PAPER_IMPUTERS, 50.0, "below"),
}


def short_name(label):
    """'hopper-medium (200,000 rows)' -> 'hopper-medium'; the ROS recording and its twin keep a mark"""
    return label.split(" (")[0] + (" ROS" if "rosbag" in label else "") + (" twin" if "53,024" in label else "")


def datasets(aggregates):
    """The datasets of the 2-dim / rate-0.7 table, in the order the report lists them."""
    return list(dict.fromkeys(d for _, d, _ in aggregates if not d.endswith(("ROS", "twin"))))


def table(aggregates):
    for agent in ["td3bc", "iql"]:
        for dataset in datasets(aggregates):
            row = {m: aggregates[(agent, dataset, m)] for m in METHODS if (agent, dataset, m) in aggregates}
            if not row:
                continue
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


def scored_repairs(rows):
    """TD3+BC trainings on a repair at 2 dims / rate 0.7 (block) of make_dataset data, by dataset:
    {(env, quality, rows): {method: ([rmse], [score])}}"""
    groups = collections.defaultdict(lambda: collections.defaultdict(lambda: ([], [])))
    for r in rows:
        if (r["agent"] == "td3bc" and r["dataset"] == "make_dataset" and r["dim_count"] == "2" and r["rate"] == "0.7"
                and r["pattern"] == "block" and r["rmse"] and r["final_score"]):
            per_method = groups[(r["env"], r["quality"], int(r["dataset_size"]))][r["method"]]
            per_method[0].append(float(r["rmse"]))
            per_method[1].append(float(r["final_score"]))
    return groups


def ranks(values):
    return np.argsort(np.argsort(values)).astype(float)  # the imputers' means have no ties in practice


def rank_correlations(rx, orderings):
    """Spearman's rho of the ranks `rx` with each row of `orderings` (each a permutation of the same ranks, so both
    have one variance)."""
    centred = rx - rx.mean()
    return ((orderings - orderings.mean(axis=-1, keepdims=True)) @ centred) / np.sum(centred ** 2)


def spearman_exact(x, y):
    """Spearman's rho of two short series and its exact two-sided permutation p-value (every ordering of y; the
    t approximation scipy uses is wrong for a handful of points: it gives p = 0 for four points in order)."""
    rx, ry = ranks(x), ranks(y)
    rho = rank_correlations(rx, ry)
    every = rank_correlations(rx, np.array(list(itertools.permutations(ry))))
    return rho, float(np.mean(np.abs(every) >= abs(rho) - 1e-12))


def rank_verdict(rho, p, seeds):
    """As with the intervals, fewer than MIN_SEEDS seeds per imputer settle nothing."""
    return "unsettled" if seeds < MIN_SEEDS or p >= 0.05 else "supported" if rho < 0 else "contradicted"


def floor_of_p(imputers):
    """What the exact test cannot show with so few imputers: its smallest two-sided p is that of a perfect ranking,
    2 of the n! orderings."""
    floor = 2.0 / math.factorial(imputers)
    return f"; with {imputers} imputers p cannot go below {floor:.3f}" if floor >= 0.05 else ""


def rmse_and_score(rows):
    """Spearman's rho of mean RMSE and mean score across the imputers (the imputer is the unit; seeds averaged),
    per dataset with its exact permutation p, and over all datasets together: the mean of their rhos, tested by
    permuting the scores within each dataset (200,000 seeded draws). Returns the claim's verdicts."""
    per_dataset = {}
    groups = scored_repairs(rows)
    sizes = collections.Counter((env, quality) for env, quality, _ in groups)
    for (env, quality, size), per_method in sorted(groups.items()):
        methods = sorted(per_method)
        if len(methods) < 3:
            continue
        rmse = [np.mean(per_method[m][0]) for m in methods]
        score = [np.mean(per_method[m][1]) for m in methods]
        rho, p = spearman_exact(rmse, score)
        name = f"{env}-{quality}" + (f" ({size:,} rows)" if sizes[(env, quality)] > 1 else "")
        seeds = min(len(per_method[m][0]) for m in methods)
        per_dataset[name] = (rho, p, len(methods), seeds, ranks(rmse), ranks(score))
        print(f"TD3+BC {name}: Spearman rho {rho:.2f} (exact p = {p:.3f}) over {len(methods)} imputers, "
              f"{seeds}+ seeds each; RMSE", {m: round(float(r), 3) for m, r in zip(methods, rmse)})
    verdicts = {name: (rank_verdict(rho, p, seeds),
                       f"rho {rho:.2f}, exact p = {p:.3f} over {n} imputers ({seeds}+ seeds each)" + floor_of_p(n))
                for name, (rho, p, n, seeds, _, _) in per_dataset.items()}
    if len(per_dataset) > 1:
        rng = np.random.default_rng(0)
        observed = np.mean([v[0] for v in per_dataset.values()])
        null = np.zeros(200000)
        for _, _, n, _, rx, ry in per_dataset.values():
            shuffled = np.argsort(rng.random((null.size, n)), axis=1).astype(float)  # a random ranking per draw
            null += rank_correlations(rx, shuffled)
        null /= len(per_dataset)
        p = float((np.sum(np.abs(null) >= abs(observed) - 1e-12) + 1) / (null.size + 1))  # never 0 from draws
        print(f"TD3+BC, {len(per_dataset)} datasets together: mean rho {observed:.2f} (permutation p = {p:.4f})")
        seeds = min(v[3] for v in per_dataset.values())
        verdicts["all datasets"] = (rank_verdict(observed, p, seeds),
                                    f"mean rho {observed:.2f}, permutation p = {p:.4f} over "
                                    f"{len(per_dataset)} datasets ({seeds}+ seeds per imputer)")
    return verdicts


def welch_interval(method, oracle, line):
    """95% Welch t interval of mean(method) - line/100 * mean(oracle): with a handful of seeds a percentile bootstrap
    is narrower than the spread warrants; the t quantile at Welch-Satterthwaite's degrees of freedom is not."""
    a, b = np.asarray(method, float), line / 100.0 * np.asarray(oracle, float)
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    half = student_t.ppf(0.975, (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))) * np.sqrt(va + vb)
    difference = a.mean() - b.mean()
    return difference - half, difference + half


def verdict(aggregate, oracle, line, side):
    """supported / contradicted / unsettled for one method against `line` percent of the oracle: the bootstrap
    interval of percent of oracle and the Welch interval of the difference must both be on one side of it."""
    low, high = aggregate["percent_of_oracle_ci95"]
    text = f"{aggregate['percent_of_oracle']:.0f}% [{low:.0f}, {high:.0f}], n={aggregate['n']}"
    if aggregate["n"] < MIN_SEEDS or oracle["n"] < MIN_SEEDS:
        return "unsettled", text + f" (fewer than {MIN_SEEDS} seeds)"
    t_low, t_high = welch_interval(aggregate["scores"], oracle["scores"], line)
    text += f", Welch [{t_low:+.1f}, {t_high:+.1f}] points from the line"
    below = high < line and t_high < 0
    above = low >= line and t_low >= 0
    on_side, off_side = (below, above) if side == "below" else (above, below)
    return ("supported" if on_side else "contradicted" if off_side else "unsettled"), text


def claims(aggregates, rmse_verdicts):
    for key, (claim, methods, line, side) in CLAIMS.items():
        print(f"claim: {claim} (line {line:.0f}% of the oracle, {side})")
        for agent in ["td3bc", "iql"]:
            for dataset in datasets(aggregates):
                if key == "collapse" and not dataset.startswith("hopper"):
                    continue
                oracle = aggregates.get((agent, dataset, "oracle"))
                found = [(m, verdict(aggregates[(agent, dataset, m)], oracle, line, side)) for m in methods
                         if (agent, dataset, m) in aggregates and oracle]
                if not found:
                    continue
                words = {v for _, (v, _) in found}
                # collapse: every imputer must lose most of the score; one that keeps more contradicts it
                overall = ("contradicted" if "contradicted" in words else
                           "supported" if words == {"supported"} else "unsettled")
                print(f"  {agent} {dataset}: {overall}; " + "; ".join(f"{m} {t}" for m, (_, t) in found))
    print("claim: a lower RMSE gives a higher score (Spearman over the imputers, p < 0.05)")
    for name, (word, text) in rmse_verdicts.items():
        print(f"  td3bc {name}: {word}; {text}")


# Windows of a learning curve (updates, both ends included): each training's mean evaluation there. 10k-20k is centred
# on the quick preset's 15k updates; 250k-300k is the converged preset's last evaluations.
WINDOWS = [(10000, 20000), (50000, 100000), (150000, 200000), (250000, 300000)]


def along_training(folder):
    """Percent of the oracle (IQM over seeds, 95% bootstrap interval) in each WINDOWS span of the TD3+BC learning
    curves at 2 dims / rate 0.7: whether a repair falls behind the oracle early or only once the oracle learns on.
    The curves are the report's report/curves.csv (Fig. 10's, every evaluation of every training)."""
    try:
        with open(f"{folder}/report/curves.csv", newline="") as f:
            evaluations = [r for r in csv.DictReader(f) if r["agent"] == "td3bc"]
    except FileNotFoundError:
        return
    curves = collections.defaultdict(list)  # (dataset, method, seed) -> [(updates, score)]
    for r in evaluations:
        curves[(short_name(r["dataset"]), r["method"], r["seed"])].append((int(r["updates"]),
                                                                          float(r["normalized_score"])))
    scores = collections.defaultdict(lambda: collections.defaultdict(list))  # (dataset, window) -> method -> [score]
    for (dataset, method, _), curve in curves.items():
        for low, high in WINDOWS:
            inside = [score for updates, score in curve if low <= updates <= high]
            if inside:
                scores[(dataset, (low, high))][method].append(np.mean(inside))
    for (dataset, (low, high)), per_method in sorted(scores.items()):
        oracle = report_stats.aggregate(per_method.get("oracle", []))
        if oracle is None:
            continue
        parts = [f"oracle {oracle.mean:.1f}"]
        for method in METHODS[1:]:
            ours = report_stats.aggregate(per_method.get(method, []))
            percent = report_stats.percent_of_oracle(ours, oracle)
            if percent:
                seeds = "" if ours.n == oracle.n else f" (n={ours.n})"
                parts.append(f"{method} {ours.mean:.1f}{seeds}: {percent[0]:.0f}% [{percent[1]:.0f}, {percent[2]:.0f}]")
        print(f"td3bc {dataset} at {low // 1000}k-{high // 1000}k updates (n={oracle.n}): " + ", ".join(parts))


def rmse_order(rows):
    for env in ["halfcheetah", "walker2d", "hopper"]:
        for rate in ["0.1", "0.3", "0.5", "0.7", "0.9"]:
            per_method = collections.defaultdict(list)
            for r in rows:
                if r["grid"] == "fig7" and r["env"] == env and r["rate"] == rate and r["rmse"]:
                    per_method[r["method"]].append(float(r["rmse"]))
            order = sorted(per_method, key=lambda m: np.mean(per_method[m]))
            if not order:
                continue
            print(env, rate, " < ".join(f"{m}:{np.mean(per_method[m]):.3f}" for m in order))


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "docs/results/quick-5seeds"
    with open(f"{folder}/report/report.json") as f:
        report = json.load(f)
    aggregates = {(a["agent"], short_name(a["dataset"]), a["method"]): a for a in report["aggregates"]}
    rows = []
    for path in sorted(glob.glob(f"{folder}/shards/seed*/results.csv")):
        with open(path, newline="") as f:
            rows += list(csv.DictReader(f))
    table(aggregates)
    print()
    percents(aggregates)
    print()
    rmse_verdicts = rmse_and_score(rows)
    along_training(folder)
    rmse_order(rows)
    hopper = [float(r["final_score"]) for r in rows if r["env"] == "hopper" and r["grid"] == "fig8" and
              r["final_score"] and r["method"] not in ("mean", "hold_last")]
    if hopper:
        print("hopper's lowest seed score (all but Mean and hold-last):", min(hopper))
    for key, a in aggregates.items():
        if key[1].endswith(("ROS", "twin")):
            print(key, f"{a['mean']:.2f} ± {a['std']:.2f} (n={a['n']})")
    print()
    claims(aggregates, rmse_verdicts)


if __name__ == "__main__":
    main()
