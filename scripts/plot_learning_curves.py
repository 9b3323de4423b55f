#!/usr/bin/python3
"""Learning curves of train_agent runs (their curve.csv) as one PNG.

    scripts/plot_learning_curves.py RUN_DIR_OR_CSV [...] --out curves.png [--metric eval_normalized_mean]
        [--label NAME ...] [--title TEXT]

Each run is one line (mean over evaluation episodes, with a ±std band when the CSV has the std
column). Runs whose label (default: the run directory's name) repeats, e.g. several seeds, are also
averaged into one bold line. The legend gives each run's final score: the mean of its last five
evaluations, the number train_agent reports."""
import argparse
import collections
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curve(path):
    if os.path.isdir(path):
        path = os.path.join(path, "curve.csv")
    if not os.path.exists(path):
        raise SystemExit(f"plot_learning_curves: error: {path}: no such file")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_learning_curves: error: {path}: no evaluations yet")
    return path, rows


def column(rows, name, path):
    if name not in rows[0]:
        raise SystemExit(f"plot_learning_curves: error: {path}: no column '{name}' (has: {', '.join(rows[0])})")
    return [float(row[name]) if row[name] not in ("", "nan") else math.nan for row in rows]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="run directories (with curve.csv) or CSV files")
    parser.add_argument("--out", required=True, help="PNG to write")
    parser.add_argument("--metric", default="eval_normalized_mean",
                        help="column to plot (eval_normalized_mean, eval_return_mean, critic_loss ...)")
    parser.add_argument("--label", action="append", help="one label per run, in order")
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    if args.label and len(args.label) != len(args.runs):
        raise SystemExit("plot_learning_curves: error: give one --label per run")

    std_metric = args.metric.replace("_mean", "_std") if args.metric.endswith("_mean") else None
    figure, axes = plt.subplots(figsize=(8, 5))
    groups = collections.defaultdict(list)
    for index, run in enumerate(args.runs):
        path, rows = read_curve(run)
        label = args.label[index] if args.label else os.path.basename(os.path.dirname(os.path.abspath(path)))
        steps = column(rows, "step", path)
        values = column(rows, args.metric, path)
        last = [v for v in values[-5:] if not math.isnan(v)]
        final = sum(last) / len(last) if last else math.nan
        line, = axes.plot(steps, values, linewidth=1.0, alpha=0.8, label=f"{label} (last 5: {final:.1f})")
        if std_metric and std_metric in rows[0]:
            spread = column(rows, std_metric, path)
            axes.fill_between(steps, [v - s for v, s in zip(values, spread)], [v + s for v, s in zip(values, spread)],
                              color=line.get_color(), alpha=0.12, linewidth=0)
        groups[label].append((steps, values))
    for label, curves in groups.items():
        if len(curves) < 2:
            continue
        length = min(len(steps) for steps, _ in curves)
        mean = [sum(values[i] for _, values in curves) / len(curves) for i in range(length)]
        axes.plot(curves[0][0][:length], mean, linewidth=2.5, label=f"{label} mean of {len(curves)}")
    axes.set_xlabel("update step")
    axes.set_ylabel(args.metric.replace("_", " "))
    axes.set_title(args.title)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    temporary = args.out + ".tmp"  # renamed at the end: a failed run leaves no half-written PNG
    figure.savefig(temporary, dpi=120, format="png")
    os.replace(temporary, args.out)
    print(f"wrote {args.out} ({len(args.runs)} run(s), metric {args.metric})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
