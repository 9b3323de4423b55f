#!/usr/bin/python3
"""The report of an experiment run: the paper's Tables 1-4 and Figures 2, 5-9 from the run's results.

    scripts/experiment_report.py RUN_DIR [RUN_DIR ...] [--out FIRST_RUN_DIR/report] [--bin BUILD/bin]

Reads each RUN_DIR/results.csv (one row per cell; results.json adds the run's name and exact values) and
merges the folders by cell id (shards of one grid: see report_runs.py; a cell two folders finished
differently is named in the report and the exit code is 1). Writes report.md, headline.md, report.json
(what each figure drew, the aggregates over seeds) and the PNGs fig2_score_vs_rate, fig5_dcor,
fig6_score_vs_rate_dims, fig7_rmse_box, fig8_bars, fig9_pca into --out. Scores are mean ± std (numpy's,
ddof=0) over seeds of each cell's final score, with the seed count; the Aggregates add the IQM and
percent of oracle with 95% bootstrap intervals (report_stats.py). The paper's published number
(scripts/paper_results.json) sits in square brackets next to ours wherever the run holds a cell of the same
dataset name, rate and dims. Every table and figure shows only what the run holds and names the cells it
misses; a figure with nothing to show is still written, saying why. Fig. 5 runs BIN/dcor_matrix on the
datasets."""
import argparse
import csv
import json
import os
import subprocess
import sys
from collections import defaultdict

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from report_runs import ReadError, load_runs  # noqa: E402
from report_stats import aggregate, percent_of_oracle  # noqa: E402

# what competes for bold: the repairs, in impute_dataset's order (imputerMethods), not oracle or discard
IMPUTERS = ["zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "corimp_seq"]
METHODS = ["oracle", *IMPUTERS, "discard"]  # an experiment's methods, as knownMethods() lists them
LABEL = {"oracle": "Oracle", "zero": "Zero", "mean": "Mean", "hold_last": "Hold-last", "interpolate": "Interp.",
         "mice": "LR", "knn": "KNN", "corimp": "CORIMP", "corimp_ctx": "CORIMP-ctx", "corimp_seq": "CORIMP-seq",
         "discard": "Discard"}
COLOR = {"oracle": "black", "zero": "tab:blue", "mean": "tab:green", "hold_last": "tab:olive", "interpolate": "tab:cyan",
         "mice": "tab:purple", "knn": "tab:orange", "corimp": "tab:red", "corimp_ctx": "tab:brown",
         "corimp_seq": "tab:pink", "discard": "tab:gray"}
ENVS = ["halfcheetah", "walker2d", "hopper"]  # the paper's row order
QUALITIES = ["medium", "medium-expert", "expert", "random"]
AGENT_NAME = {"td3bc": "TD3+BC", "iql": "IQL"}
# Table number -> (agent, what varies, the fixed setting), as in the paper.
TABLES = {1: ("td3bc", "rate", ("dim_count", 2)), 2: ("iql", "rate", ("dim_count", 2)),
          3: ("td3bc", "dim_count", ("rate", 0.5)), 4: ("iql", "dim_count", ("rate", 0.5))}


def fail(message):
    raise SystemExit(f"experiment_report: error: {message}")


def stats(values):
    """mean, std, n, IQM and its 95% bootstrap interval of some seeds' scores (report_stats.Aggregate)."""
    return aggregate(values)


def score_groups(cells, **where):
    """Seed scores grouped by (label, method, dim_count, rate) among the scored cells matching `where`."""
    groups = defaultdict(list)
    for c in cells:
        if c["scored"] and c["method"] != "oracle" and all(c[k] == v for k, v in where.items()):
            groups[(c["label"], c["method"], c["dim_count"], c["rate"])].append(c["final_score"])
    return groups


def oracle_scores(cells, agent):
    """The oracle trains on the complete data, so one oracle serves every rate and dim count of a dataset."""
    # Each (dataset, seed) once: the oracle cells of every rate and dim count are rows of one training.
    by_seed = {}
    for c in cells:
        if c["scored"] and c["method"] == "oracle" and c["agent"] == agent:
            by_seed[(c["label"], c["seed"])] = c["final_score"]
    groups = defaultdict(list)
    for (label, _), score in by_seed.items():
        groups[label].append(score)
    return {label: stats(v) for label, v in groups.items()}


def labels_named(cells, name, **where):
    """The dataset labels (one per size) of the cells whose data stands for D4RL's `name`."""
    return label_order({c["label"] for c in cells if c["name"] == name and all(c[k] == v for k, v in where.items())})


def unfinished(cells, wanted):
    return [c for c in cells if c["status"] != "done" and wanted(c)]


def missing_line(cells):
    if not cells:
        return "Missing cells here: none."
    names = ", ".join(f"`{c['cell']}` ({c['status']})" for c in cells[:12])
    more = f" and {len(cells) - 12} more" if len(cells) > 12 else ""
    return f"Missing cells here ({len(cells)}, see Missing cells): {names}{more}."


def label_order(labels):
    def key(label):
        env, _, rest = label.partition("-")
        quality = rest.split(" (")[0]
        return (QUALITIES.index(quality) if quality in QUALITIES else 9, ENVS.index(env) if env in ENVS else 9, label)
    return sorted(labels, key=key)


# ---- the paper's numbers ----

class Paper:
    """Tables 1-4 as transcribed in paper_results.json, looked up by our table number, one of our dataset
    labels and a row: a label's numbers are those of the D4RL dataset it stands for (report_runs.dataset_names),
    none for data of its own."""

    def __init__(self, path, cells):
        with open(path) as f:
            self.tables = json.load(f)["tables"]
        self.names = {c["label"]: c["name"] for c in cells}

    def name(self, label):
        # a label no cell has is a paper-only row of the headline: the D4RL name itself
        return self.names.get(label, label)

    def row(self, table, label, x):
        t = self.tables[str(table)]
        name = self.name(label)
        return next((r for r in t["rows"] if name and r["dataset"] == name and r[t["vary"]] == x), None)

    def cell(self, table, label, x, method):
        if method == "oracle":
            return self.tables[str(table)]["oracle"].get(self.name(label))
        row = self.row(table, label, x)
        return row.get(method) if row else None

    def series(self, table, label, method, xs=None):
        """(x, mean) points of one method over a table's varying axis, for the figures."""
        t = self.tables[str(table)]
        name = self.name(label)
        rows = [r for r in t["rows"] if name and r["dataset"] == name and (xs is None or r[t["vary"]] in xs)]
        return [(r[t["vary"]], r[method][0]) for r in rows if r.get(method) and r[method][0] is not None]


def fmt(s, bold=False, paper=None):
    """Ours as mean ± std with the seed count (one seed has no spread and says so), the paper's mean after it
    in square brackets."""
    if s is None:
        return "–"
    text = f"{s.mean:.2f} (one seed)" if s.n == 1 else f"{s.mean:.2f} ± {s.std:.2f} (n={s.n})"
    if bold:
        text = f"**{text}**"
    if paper is not None:
        text += f" [{paper[0]:.2f}]"
    return text


# ---- Tables 1-4 ----

def score_table(cells, paper, number, pattern):
    agent, vary, (fixed, value) = TABLES[number]
    where = dict(agent=agent, pattern=pattern, **{fixed: value})
    groups = score_groups(cells, **where)
    oracles = oracle_scores(cells, agent)
    methods = [m for m in METHODS[1:] if any(k[1] == m for k in groups)]
    with_paper = pattern == "block"  # the paper's protocol is block masking only
    rel_methods = [m for m in ("corimp", "corimp_ctx") if m in methods]
    head = ["Dataset", "mr" if vary == "rate" else "md", "Oracle"] + [LABEL[m] for m in methods] + \
           [f"Rel. % {LABEL[m]}" for m in rel_methods]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    held = 0
    for label in label_order({k[0] for k in groups}):
        paper_label = label if with_paper else None
        xs = sorted({k[3] if vary == "rate" else k[2] for k in groups if k[0] == label})
        oracle = oracles.get(label)
        row_means = defaultdict(list)
        for x in xs:
            key = lambda m: (label, m, value if fixed == "dim_count" else x, x if vary == "rate" else value)
            s = {m: stats(groups.get(key(m), [])) for m in methods}
            best = max((m for m in IMPUTERS if s.get(m)), key=lambda m: s[m][0], default=None)
            pub = (lambda m: paper.cell(number, paper_label, x, m)) if paper_label else (lambda m: None)
            held += sum(1 for m in methods if s[m] and pub(m)) + (x == xs[0] and bool(oracle and pub("oracle")))
            row = [label, f"{x:g}", fmt(oracle, paper=pub("oracle"))]
            row += [fmt(s[m], bold=m == best, paper=pub(m)) for m in methods]
            published_rel = paper.row(number, paper_label, x) if paper_label else None
            for m in rel_methods:
                rel = f"{100 * s[m][0] / oracle[0]:.2f}%" if s[m] and oracle and oracle[0] else "–"
                if m == "corimp" and published_rel and published_rel.get("rel") is not None and rel != "–":
                    rel += f" [{published_rel['rel']:.2f}%]"
                row.append(rel)
            for m in methods:
                row_means[m].append(s[m][0] if s[m] else None)
            lines.append("| " + " | ".join(row) + " |")
        lines.append(average_row(label, oracle, methods, rel_methods, row_means))
    if len(lines) == 2:
        return None, 0
    return "\n".join(lines), held


def average_row(label, oracle, methods, rel_methods, row_means):
    """The paper's Average row: the mean over the rows, only for a method present in every row."""
    avg = {m: float(np.mean(v)) if v and None not in v else None for m, v in row_means.items()}
    cells = [f"{avg[m]:.2f}" if avg[m] is not None else "–" for m in methods]
    rels = [f"{100 * avg[m] / oracle[0]:.2f}%" if avg[m] is not None and oracle and oracle[0] else "–"
            for m in rel_methods]
    return "| " + " | ".join([f"{label} average", "", f"{oracle[0]:.2f}" if oracle else "–"] + cells + rels) + " |"


def tables_section(cells, paper):
    out = ["## Tables 1–4: normalised score, mean ± std over seeds", "",
           "Ours first: mean ± std (numpy's, ddof=0) over n seeds; a cell of one seed says so and has no spread. "
           "The paper's published mean (three seeds, D4RL's 1M-row files) in square brackets where the run "
           "holds a cell of the same dataset name, rate and dims. Bold: the best mean among the imputers of the "
           "row (not Oracle or Discard); the intervals in Aggregates say whether it is better. Rel. % = "
           "method / Oracle · 100 (the paper's definition, of means), the paper's CORIMP Rel. in square brackets. "
           "LR is MICE (BayesianRidge), as in the paper. The average row is the mean of the row means.", ""]
    patterns = sorted({c["pattern"] for c in cells if c["scored"] and c["method"] != "oracle"},
                      key=lambda p: (p != "block", p))
    for number, (agent, vary, (fixed, value)) in TABLES.items():
        for pattern in patterns or ["block"]:
            what = f"missing rate at {value} dims" if vary == "rate" else f"missing dims at rate {value}"
            out += [f"### Table {number}{'' if pattern == 'block' else f' ({pattern} masking)'}: "
                    f"{AGENT_NAME[agent]}, varying {what}", ""]
            table, held = score_table(cells, paper, number, pattern)
            out += [table if table else "No scored cells of this table in this run.", ""]
            if table and pattern == "block":
                total = sum(1 for r in paper.tables[str(number)]["rows"] for m in IMPUTERS if r.get(m)) + \
                    len(paper.tables[str(number)]["oracle"])
                out.append(f"This run holds {held} of the paper's {total} cells of this table.")
            seeds = sorted({len(v) for v in score_groups(cells, agent=agent, pattern=pattern,
                                                         **{fixed: value}).values()})
            if seeds:
                out.append(f"Seeds per cell: {', '.join(map(str, seeds))}.")
            wanted = lambda c: c["agent"] == agent and (c["method"] == "oracle" or
                                                        (c["pattern"] == pattern and c[fixed] == value))
            out += ["", missing_line(unfinished(cells, wanted)), ""]
    return out


def aggregate_rows(cells):
    """Every scored cell's aggregate over seeds with its percent of oracle: the Aggregates table and JSON."""
    rows = []
    patterns = sorted({c["pattern"] for c in cells if c["scored"] and c["method"] != "oracle"},
                      key=lambda p: (p != "block", p))
    for agent in [a for a in AGENT_NAME if any(c["scored"] and c["agent"] == a for c in cells)]:
        oracles = oracle_scores(cells, agent)
        groups = {p: score_groups(cells, agent=agent, pattern=p) for p in patterns}
        for label in label_order(set(oracles) | {k[0] for g in groups.values() for k in g}):
            if label in oracles:
                rows.append(dict(agent=agent, dataset=label, pattern=None, dim_count=None, rate=None,
                                 method="oracle", scores=oracles[label], oracle=None))
            for pattern in patterns:
                keys = sorted((k for k in groups[pattern] if k[0] == label),
                              key=lambda k: (k[2], k[3], METHODS.index(k[1])))
                for key in keys:
                    s = stats(groups[pattern][key])
                    rows.append(dict(agent=agent, dataset=label, pattern=pattern, dim_count=key[2], rate=key[3],
                                     method=key[1], scores=s, oracle=percent_of_oracle(s, oracles.get(label))))
    return rows


def aggregates_section(rows):
    out = ["## Aggregates over seeds", "",
           "Per cell: the seed count n, mean ± std, the interquartile mean (IQM: the mean of the middle half of "
           "the seeds, as rliable and CORL report) with its 95% percentile-bootstrap interval over seeds (2,000 "
           "resamples, seeded), and IQM / the oracle's IQM · 100 with its interval (method and oracle seeds "
           "resampled independently). With fewer than four seeds the IQM is the mean; with one seed the interval "
           "is the point itself and with two it is the two seeds' range, so neither settles anything "
           "(scripts/experiment_numbers.py gives no verdict below three seeds).", ""]
    if not rows:
        return out + ["No scored cells in this run.", ""]
    out += ["| Agent | Dataset | Pattern | Dims | Rate | Method | n | Mean ± std | IQM [95% CI] | % of oracle [95% CI] |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        s, pct = r["scores"], r["oracle"]
        setting = ["–", "–", "–"] if r["method"] == "oracle" else [r["pattern"], str(r["dim_count"]), f"{r['rate']:g}"]
        seeds = f"{s.n} (one seed)" if s.n == 1 else str(s.n)
        out.append("| " + " | ".join([AGENT_NAME[r["agent"]], r["dataset"]] + setting + [
            LABEL[r["method"]], seeds, f"{s.mean:.2f} ± {s.std:.2f}", f"{s.iqm:.2f} [{s.low:.2f}, {s.high:.2f}]",
            "–" if pct is None else f"{pct[0]:.1f}% [{pct[1]:.1f}, {pct[2]:.1f}]"]) + " |")
    return out + [""]


def aggregates_json(rows):
    def one(r):
        s, pct = r["scores"], r["oracle"]
        return {**{k: r[k] for k in ("agent", "dataset", "pattern", "dim_count", "rate", "method")},
                "n": s.n, "scores": list(s.values), "mean": s.mean, "std": s.std, "iqm": s.iqm,
                "iqm_ci95": [s.low, s.high],
                "percent_of_oracle": None if pct is None else pct[0],
                "percent_of_oracle_ci95": None if pct is None else [pct[1], pct[2]]}
    return [one(r) for r in rows]


# ---- figures ----

def save(figure, path, tight=True):
    if tight:
        figure.tight_layout()
    temporary = path + ".tmp"  # renamed at the end: a failed run leaves no half-written PNG
    figure.savefig(temporary, dpi=110, format="png")
    plt.close(figure)
    os.replace(temporary, path)


def placeholder(path, title, message, drawn):
    """A figure with nothing to draw: an image saying why, and `drawn` (what report.json records) says it too."""
    figure, axes = plt.subplots(figsize=(8, 3))
    axes.axis("off")
    axes.text(0.5, 0.5, f"{title}\n\n{message}", ha="center", va="center", wrap=True, fontsize=9)
    save(figure, path, tight=False)  # one text: nothing to lay out, and a long reason must not warn
    drawn["placeholder"] = message
    return message + " (placeholder image)"


def errorline(axes, groups, dataset, method, fixed, xs_from, **style):
    """One method's mean ± std over the seeds along rate (xs_from='rate', at `fixed` dims) or dim count (at
    rate `fixed`). Returns how many points it drew."""
    points = sorted((k[3] if xs_from == "rate" else k[2], stats(v)) for k, v in groups.items()
                    if k[0] == dataset and k[1] == method and (k[2] == fixed if xs_from == "rate" else k[3] == fixed))
    if points:
        axes.errorbar([p[0] for p in points], [p[1].mean for p in points], yerr=[p[1].std for p in points],
                      capsize=2, **style)
    return len(points)


def fig2(cells, paper, path, drawn):
    """Score vs rate on halfcheetah-medium (each size held) with TD3+BC, 2 and 3 dropped dims: oracle, zero,
    CORIMP, CORIMP-ctx; the paper's curves dotted."""
    labels = labels_named(cells, "halfcheetah-medium", agent="td3bc", scored=True)
    if not labels:
        return placeholder(path, "Fig. 2", "no scored TD3+BC halfcheetah-medium cell in this run", drawn)
    groups = score_groups(cells, agent="td3bc", pattern="block")
    oracles = oracle_scores(cells, "td3bc")
    methods = ("zero", "corimp", "corimp_ctx")
    figure, panels = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for axes, dims in zip(panels, (2, 3)):
        before = drawn["points"]
        for label, ls in zip(labels, ("-", "--", "-.", ":")):
            suffix = f", {label}" if len(labels) > 1 else ""
            oracle = oracles.get(label)
            if oracle:
                axes.axhspan(oracle.mean - oracle.std, oracle.mean + oracle.std, color="black", alpha=0.08)
                axes.axhline(oracle.mean, color="black", ls=ls, label="Oracle" + suffix)
                drawn["oracle_lines"] += 1
            for method in methods:
                drawn["points"] += errorline(axes, groups, label, method, dims, "rate", color=COLOR[method], ls=ls,
                                             marker="o", label=LABEL[method] + suffix)
        if drawn["points"] == before:
            axes.text(0.5, 0.6, f"no scored Zero / CORIMP / CORIMP-ctx cell at {dims} dims", ha="center",
                      transform=axes.transAxes, fontsize=9)
        table = 1 if dims == 2 else 3  # at 3 dims the paper publishes rate 0.5 only (Table 3)
        for method in methods:  # the paper's curve goes next to ours only
            ours = any(k[0] in labels and k[1] == method and k[2] == dims for k in groups)
            pts = paper.series(table, labels[0], method, [3] if dims == 3 else None) if ours else []
            pts = [(0.5, y) for _, y in pts] if dims == 3 else pts
            if pts:
                axes.plot([p[0] for p in pts], [p[1] for p in pts], ":", marker="x", color=COLOR[method],
                          alpha=0.6, label=f"paper {LABEL[method]}")
                drawn["paper_points"] += len(pts)
        if oracles.get(labels[0]) and paper.cell(1, labels[0], None, "oracle"):
            axes.axhline(paper.cell(1, labels[0], None, "oracle")[0], ls=":", color="black", alpha=0.6,
                         label="paper Oracle")
        axes.set(title=f"TD3+BC, halfcheetah-medium, {dims} missing dims", xlabel="missing rate",
                 ylabel="normalised score", xlim=(0, 1))
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7)
    if not drawn["points"] and not drawn["oracle_lines"]:
        plt.close(figure)
        return placeholder(path, "Fig. 2", f"the run's TD3+BC halfcheetah-medium cells ({', '.join(labels)}) hold "
                           "no scored oracle and no scored Zero, CORIMP or CORIMP-ctx at 2 or 3 dims (block)", drawn)
    save(figure, path)
    return "ours solid with std bars over seeds (one line style per dataset size), the paper's dotted (Table 1; " \
           "at 3 dims Table 3's rate 0.5)"


def dcor(binary, file, work):
    out = os.path.join(work, f"dcor_{os.path.basename(file)}.csv")
    result = subprocess.run([binary, file, "--csv", out, "--max-rows", "20000"], capture_output=True, text=True)
    if result.returncode != 0:
        return None, (result.stderr.strip().splitlines() or ["dcor_matrix failed"])[-1]
    return np.loadtxt(out, delimiter=",", ndmin=2), None


def fig5(cells, binary, out, path, drawn):
    """Distance correlation between the action dims of the three medium datasets (paper Fig. 5)."""
    figure, panels = plt.subplots(1, 3, figsize=(13, 4))
    notes = []
    for axes, env in zip(panels, ("halfcheetah", "walker2d", "hopper")):
        files = sorted({c["dataset_file"] for c in cells if c["name"] == f"{env}-medium" and c["dataset_file"]})
        file = next((f for f in files if os.path.isfile(f)), None)
        matrix, why = (None, "no dataset file in the run" if not files else f"{files[0]}: no such file")
        if file and not os.path.isfile(binary):
            why = f"{binary}: no such tool (pass --bin)"
        elif file:
            matrix, why = dcor(binary, file, out)
        else:
            # A committed report keeps its matrices beside it; once the dataset is gone, the one an earlier report
            # wrote into this folder for the same file name is the record left.
            kept = (os.path.join(out, f"dcor_{os.path.basename(f)}.csv") for f in files)
            kept = next((k for k in kept if os.path.isfile(k)), None)
            if kept:
                matrix = np.loadtxt(kept, delimiter=",", ndmin=2)
                notes.append(f"{env}-medium: the dataset is gone, the matrix is the one kept in "
                             f"{os.path.basename(kept)}")
        axes.set_title(f"{env}-medium")
        if matrix is None:
            axes.axis("off")
            axes.text(0.5, 0.5, why, ha="center", va="center", wrap=True, fontsize=8)
            notes.append(f"{env}-medium skipped: {why}")
            continue
        drawn["matrices"] += 1
        image = axes.imshow(matrix, vmin=0, vmax=1, cmap="viridis")
        for (i, j), v in np.ndenumerate(matrix):
            axes.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=7, color="white" if v < 0.6 else "black")
        axes.set(xlabel="action dim", ylabel="action dim", xticks=range(len(matrix)), yticks=range(len(matrix)))
        figure.colorbar(image, ax=axes, fraction=0.046)
    if not drawn["matrices"]:
        plt.close(figure)
        return placeholder(path, "Fig. 5", "; ".join(notes), drawn)
    save(figure, path)
    return "; ".join(notes) or "dcor_matrix over the first 20000 complete rows of each file"


def fig6(cells, paper, path, drawn):
    """Sensitivity: zero-filled (the paper's "missing") and CORIMP scores vs rate at 2 dims and vs dims at 0.5,
    one panel per (agent, axis, quality) that has points, one colour per env, every dataset size held."""
    table = {("td3bc", "rate"): 1, ("iql", "rate"): 2, ("td3bc", "dim_count"): 3, ("iql", "dim_count"): 4}
    panels = []  # (agent, vary, quality, [(env, label)]) with something to draw
    for agent, vary in table:
        groups = score_groups(cells, agent=agent, pattern="block")
        fixed = 2 if vary == "rate" else 0.5
        for quality in QUALITIES:
            series = [(env, label) for env in ENVS for label in labels_named(cells, f"{env}-{quality}")
                      if any(k[0] == label and k[1] in ("zero", "corimp") and
                             (k[2] == fixed if vary == "rate" else k[3] == fixed) for k in groups)]
            if series:
                panels.append((agent, vary, quality, groups, series))
    if not panels:
        return placeholder(path, "Fig. 6", "no scored Zero or CORIMP cell at 2 dims (any rate) or at rate 0.5 "
                           "(any dims) with block masking in this run", drawn)
    columns = min(len(panels), 2)
    rows = (len(panels) + columns - 1) // columns
    figure, grid = plt.subplots(rows, columns, figsize=(6.5 * columns, 4 * rows), squeeze=False)
    for axes in grid.flat[len(panels):]:
        axes.axis("off")
    for axes, (agent, vary, quality, groups, series) in zip(grid.flat, panels):
        fixed = 2 if vary == "rate" else 0.5
        for env, label in series:
            color = {"halfcheetah": "tab:blue", "walker2d": "tab:green", "hopper": "tab:red"}[env]
            zero = 0
            for method, ls, marker in (("zero", "-", "o"), ("corimp", "--", "s")):  # one rate draws no line
                n = errorline(axes, groups, label, method, fixed, vary, color=color, ls=ls, marker=marker,
                              label=f"{label} {LABEL[method]}")
                drawn["points"] += n
                zero = zero or (n if method == "zero" else 0)
            pts = paper.series(table[(agent, vary)], label, "zero") if zero else []
            if pts:
                axes.plot(*zip(*pts), ":", marker="x", color=color, alpha=0.5, label=f"{env} paper Zero")
                drawn["paper_points"] += len(pts)
        drawn["panels"] += 1
        axes.set(title=f"{AGENT_NAME[agent]}, {quality}", ylabel="normalised score",
                 xlabel="missing rate (2 dims)" if vary == "rate" else "missing dims (rate 0.5)")
        axes.grid(alpha=0.3)
        axes.legend(fontsize=6)
    save(figure, path)
    return "solid: zero-filled (the paper's sensitivity curves), dashed: CORIMP, mean ± std over seeds; dotted: " \
           "the paper's Zero"


def fig7(cells, path, drawn):
    """RMSE over the dropped entries: per dataset, pattern and dim count a panel, per rate and method a box over
    the seeds with every seed a dot (a one-seed group is its dot alone)."""
    variants = {}
    for c in cells:  # an RMSE-only cell and the trained cells on the same imputed data are one variant
        if c["status"] == "done" and c["rmse"] is not None and c["method"] in IMPUTERS:
            variants[(c["label"], c["pattern"], c["dim_count"], c["rate"], c["method"], c["seed"])] = c["rmse"]
    if not variants:
        return placeholder(path, "Fig. 7", "no cell with an RMSE in this run", drawn)
    keys = {k[:3] for k in variants}
    keys = sorted(keys, key=lambda k: (label_order({x[0] for x in keys}).index(k[0]), k[1] != "block", k[1], k[2]))
    figure, panels = plt.subplots(len(keys), 1, figsize=(11, 3.2 * len(keys)), squeeze=False)
    methods = [m for m in IMPUTERS if any(k[4] == m for k in variants)]
    width = 0.8 / len(methods)
    for axes, (label, pattern, dims) in zip(panels[:, 0], keys):
        here = {k: v for k, v in variants.items() if k[:3] == (label, pattern, dims)}
        rates = sorted({k[3] for k in here})
        for i, method in enumerate(methods):
            for j, rate in enumerate(rates):
                values = [v for k, v in here.items() if k[3] == rate and k[4] == method]
                if not values:
                    continue
                x = j + (i - (len(methods) - 1) / 2) * width
                if len(values) > 1:
                    box = axes.boxplot([values], positions=[x], widths=width * 0.9, patch_artist=True,
                                       medianprops={"color": "black"}, showfliers=False)
                    box["boxes"][0].set(facecolor=COLOR[method], alpha=0.35)
                    drawn["boxes"] += 1
                axes.plot([x] * len(values), values, "o", ms=3.5, color=COLOR[method], mec="black", mew=0.4)
                drawn["dots"] += len(values)
            axes.plot([], [], "s", color=COLOR[method], label=LABEL[method])
        axes.set_xticks(range(len(rates)), [f"{r:g}" for r in rates])
        seeds = sorted({k[5] for k in here})
        axes.set(title=f"{label}, {dims} dims, {pattern}: seeds {', '.join(map(str, seeds))}",
                 xlabel="missing rate", ylabel="RMSE")
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7, ncol=len(methods))
        drawn["panels"] += 1
    save(figure, path)
    return f"{len(variants)} (dataset, pattern, dims, rate, method, seed) variants: a dot per seed, a box where " \
           "there are two or more"


def fig8(cells, paper, path, drawn):
    """Bars at 2 dims / rate 0.7 per dataset and agent: mean with std error bars and a dot per seed; the paper's
    numbers (Tables 1, 2 at mr = 0.7) as diamonds on the bars of the same dataset name."""
    agents = [a for a in AGENT_NAME if any(c["scored"] and c["agent"] == a for c in cells)]
    if not agents:
        return placeholder(path, "Fig. 8", "no scored cells in this run", drawn)
    figure, panels = plt.subplots(len(agents), 1, figsize=(12, 4 * len(agents)), squeeze=False)
    for axes, agent in zip(panels[:, 0], agents):
        groups = score_groups(cells, agent=agent, pattern="block", dim_count=2, rate=0.7)
        oracles = oracle_scores(cells, agent)
        labels = label_order({k[0] for k in groups})
        methods = [m for m in METHODS if m == "oracle" or any(k[1] == m for k in groups)]
        width = 0.8 / max(len(methods), 1)
        named = set()  # one legend entry per method and for the paper
        for i, method in enumerate(methods):
            for j, label in enumerate(labels):
                s = oracles.get(label) if method == "oracle" else stats(groups.get((label, method, 2, 0.7), []))
                if not s:
                    continue
                x = j + (i - (len(methods) - 1) / 2) * width
                axes.bar(x, s.mean, width, yerr=s.std if s.n > 1 else None, color=COLOR[method], capsize=2,
                         alpha=0.85, label=None if method in named else LABEL[method])
                named.add(method)
                drawn["bars"] += 1
                drawn["error_bars"] += s.n > 1
                axes.plot([x] * s.n, s.values, "o", ms=2.5, color="black", alpha=0.6)
                drawn["seed_dots"] += s.n
                pub = paper.cell(1 if agent == "td3bc" else 2, label, 0.7, method)
                if pub:
                    axes.plot(x, pub[0], "D", mfc="white", mec="black", ms=6, label=None if "paper" in named else "paper")
                    named.add("paper")
                    drawn["paper_markers"] += 1
        axes.set_xticks(range(len(labels)), labels, fontsize=8)
        axes.set(title=f"{AGENT_NAME[agent]}, 2 missing dims, rate 0.7", ylabel="normalised score")
        axes.grid(alpha=0.3, axis="y")
        axes.legend(fontsize=7, ncol=4)
    if not drawn["bars"]:
        plt.close(figure)
        return placeholder(path, "Fig. 8", "no scored cell at 2 dims / rate 0.7 (block) in this run", drawn)
    save(figure, path)
    return "bars: ours, mean with std error bars over seeds (none for one seed), a dot per seed; diamonds: the " \
           "paper's (Table 1 / Table 2, mr = 0.7) where the dataset name is the paper's"


def read_curve(agent_dir):
    """(updates, normalised score) of each evaluation of a training's curve.csv, or None without one."""
    path = os.path.join(agent_dir, "curve.csv") if agent_dir else ""
    if not path or not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return [(int(row["updates"]), float(row["eval_normalized_mean"])) for row in csv.DictReader(f)]


def fig10(cells, path, drawn, curves_csv):
    """Learning curves at 2 dims / rate 0.7 (and the oracle): the normalised score of each evaluation against the
    updates, per agent and dataset, the mean over seeds with a band of ± one std; every curve to `curves_csv`."""
    series = defaultdict(dict)  # (agent, label, method) -> {seed: [(updates, score)]}
    wanted = 0
    for c in cells:
        if c["scored"] and (c["method"] == "oracle" or (c["dim_count"] == 2 and c["rate"] == 0.7 and
                                                        c["pattern"] == "block")):
            wanted += 1
            curve = read_curve(c["agent_dir"])
            if curve:
                series[(c["agent"], c["label"], c["method"])][c["seed"]] = curve
    with open(curves_csv, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["agent", "dataset", "method", "seed", "updates", "normalized_score"])
        for (agent, label, method), seeds in sorted(series.items()):
            for seed, curve in sorted(seeds.items()):
                out.writerows([agent, label, method, seed, u, f"{v:.6g}"] for u, v in curve)
    panels = sorted({(a, l) for a, l, _ in series}, key=lambda p: (list(AGENT_NAME).index(p[0]), p[1]))
    if not panels:
        why = (f"the curve.csv of each of its {wanted} trainings is gone (neither in its agent_dir nor in the run "
               "folder's runs/)") if wanted else "no scored training at 2 dims / rate 0.7 (block) or of the oracle"
        return placeholder(path, "Learning curves", why, drawn)
    columns = min(len(panels), 4)
    rows = (len(panels) + columns - 1) // columns
    figure, grid = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.2 * rows), squeeze=False)
    for axes, (agent, label) in zip(grid.flat, panels):
        for method in METHODS:
            seeds = series.get((agent, label, method))
            if not seeds:
                continue
            length = min(len(curve) for curve in seeds.values())  # an unfinished seed shortens the mean
            updates = [u for u, _ in next(iter(seeds.values()))[:length]]
            scores = np.array([[v for _, v in curve[:length]] for curve in seeds.values()])
            mean, std = scores.mean(axis=0), scores.std(axis=0)
            axes.plot(updates, mean, color=COLOR[method], lw=1.4, label=f"{LABEL[method]} (n={len(seeds)})")
            drawn["lines"] += 1
            drawn["points"] += length
            if len(seeds) > 1:
                axes.fill_between(updates, mean - std, mean + std, color=COLOR[method], alpha=0.15, lw=0)
                drawn["bands"] += 1
        axes.set(title=f"{AGENT_NAME[agent]}, {label}", xlabel="updates", ylabel="normalised score")
        # 300k updates in full digits run into each other
        axes.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x / 1000:g}k" if x else "0"))
        axes.title.set_fontsize(8)
        axes.grid(alpha=0.3)
        axes.legend(fontsize=6, ncol=2)
        drawn["panels"] += 1
    for axes in list(grid.flat)[len(panels):]:
        axes.set_visible(False)
    save(figure, path)
    return "mean over seeds of each evaluation's normalised score (10 episodes), band ± one std where there are " \
           "several seeds; 2 missing dims at rate 0.7 and the oracle; every curve is in curves.csv"


def read_actions(path):
    with h5py.File(path, "r") as f:
        mask = f["action_mask"][:] if "action_mask" in f else None
        ends = f["timeouts"][:] | f["terminals"][:] if "timeouts" in f and "terminals" in f else None
        return f["actions"][:], mask, ends


def pca_segment(rows, mask, ends, length=60):
    """`length` rows of the first episode holding a missing row, from that row on: short enough that each
    step of the gait can be followed."""
    starts = np.r_[0, np.flatnonzero(ends) + 1] if ends is not None else np.array([0])
    missing = np.flatnonzero((mask == 0).any(axis=1)) if mask is not None else []
    first = int(missing[0]) if len(missing) else 0
    stop = min([int(s) for s in starts if s > first] + [rows])
    return first, min(stop, first + length)


def fig9(cells, path, drawn):
    """The paper's Fig. 9: a short walker2d-medium segment in the PCA plane of its true actions (2 dims / rate
    0.7), the truth a grey corridor, one small panel per method so no line hides another."""
    candidates = [c for c in cells if c["name"] == "walker2d-medium" and c["status"] == "done"
                  and c["pattern"] == "block" and c["dim_count"] == 2 and c["rate"] == 0.7
                  and c["method"] in IMPUTERS and c["imputed_file"]]
    present = [c for c in candidates if os.path.isfile(c["imputed_file"]) and os.path.isfile(c["dataset_file"])]
    if not present:
        why = "no walker2d-medium cell at 2 dims / rate 0.7 (block) in this run" if not candidates else \
            "the imputed files of its walker2d-medium cells at 2 dims / rate 0.7 are gone"
        return placeholder(path, "Fig. 9", why, drawn)
    # one corruption: every method repaired the same dropped entries of one dataset
    label = max(label_order({c["label"] for c in present}), key=lambda l: len({c["method"] for c in present
                                                                                if c["label"] == l}))
    seed = min(c["seed"] for c in present if c["label"] == label)
    chosen = {}
    for c in present:
        if c["label"] == label and c["seed"] == seed:
            chosen.setdefault(c["method"], c)
    truth, _, ends = read_actions(next(iter(chosen.values()))["dataset_file"])
    imputed = {m: read_actions(c["imputed_file"]) for m, c in chosen.items()}
    mask = next((v[1] for v in imputed.values() if v[1] is not None), None)
    corrupted = next((c["corrupted_file"] for c in chosen.values() if os.path.isfile(c["corrupted_file"])), None)
    if mask is None and corrupted:  # a repaired file may drop the mask; the corrupted one keeps it
        mask = read_actions(corrupted)[1]
    start, stop = pca_segment(len(truth), mask, ends)
    segment = truth[start:stop].astype(np.float64)
    centre = segment.mean(axis=0)
    _, _, vt = np.linalg.svd(segment - centre, full_matrices=False)
    project = lambda a: (a[start:stop] - centre) @ vt[:2].T
    truth_xy = project(truth)
    missing = (mask[start:stop] == 0).any(axis=1) if mask is not None else np.zeros(stop - start, bool)
    methods = [m for m in IMPUTERS if m in imputed]
    skipped = [f"{m} (shape {imputed[m][0].shape} vs truth {truth.shape})" for m in methods
               if imputed[m][0].shape != truth.shape]
    methods = [m for m in methods if imputed[m][0].shape == truth.shape]
    columns = min(len(methods), 4) or 1
    rows = (len(methods) + columns - 1) // columns
    figure, grid = plt.subplots(rows, columns, figsize=(3.3 * columns, 3.2 * rows), squeeze=False,
                                sharex=True, sharey=True)
    for axes in grid.flat[len(methods):]:
        axes.axis("off")
    for axes, method in zip(grid.flat, methods):
        xy = project(imputed[method][0])
        axes.plot(truth_xy[:, 0], truth_xy[:, 1], color="gray", lw=9, alpha=0.25, solid_capstyle="round")
        axes.plot(truth_xy[:, 0], truth_xy[:, 1], color="gray", lw=0.8)
        axes.plot(xy[:, 0], xy[:, 1], color=COLOR[method], lw=1.2)
        axes.plot(xy[missing, 0], xy[missing, 1], "o", ms=2.5, color=COLOR[method])
        axes.plot(truth_xy[0, 0], truth_xy[0, 1], "*", ms=11, color="black", zorder=5)
        axes.set_title(LABEL[method], fontsize=9)
        axes.grid(alpha=0.3)
        drawn["panels"] += 1
        drawn["points"] += len(xy)
    if not methods:
        plt.close(figure)
        return placeholder(path, "Fig. 9", "; ".join(["no imputed file matches the truth's shape"] + skipped), drawn)
    figure.suptitle(f"{label}, 2 dims / rate 0.7, seed {seed}: rows {start}–{stop - 1} in the truth's PC1/PC2",
                    fontsize=9)
    save(figure, path)
    return f"rows {start}–{stop - 1} of {label}, seed {seed}: grey corridor the truth, star its start, dots the " \
           "repaired rows" + (f"; skipped {', '.join(skipped)}" if skipped else "")


# ---- report.md, headline.md ----

def headline(cells, paper):
    """Per agent and medium dataset of the run: every method's score at 2 dims / rate 0.7, ours (the paper's
    Table 1 / Table 2 number in brackets). The paper's numbers are for D4RL's 1M-row files: a dataset of
    another size gets them too, its row label saying what it is."""
    lines = []
    for table, agent, name in ((1, "td3bc", "TD3+BC"), (2, "iql", "IQL")):
        groups = score_groups(cells, agent=agent, pattern="block", dim_count=2, rate=0.7)
        oracles = oracle_scores(cells, agent)
        labels = {c["label"] for c in cells if c["agent"] == agent and c["quality"] == "medium" and c["name"]}
        if table == 1:  # the paper's numbers for an env the run has no medium data of
            labels |= {f"{env}-medium" for env in ENVS
                       if not any(c["name"] == f"{env}-medium" and c["agent"] == agent for c in cells)}
        if not labels:
            continue
        methods = [m for m in METHODS if table == 1 or m == "oracle" and oracles or any(k[1] == m for k in groups)]
        rows = ["| Dataset | " + " | ".join(LABEL[m] for m in methods) + " |", "|" + "---|" * (len(methods) + 1)]
        for label in label_order(labels):
            s = {m: oracles.get(label) if m == "oracle" else stats(groups.get((label, m, 2, 0.7), [])) for m in methods}
            pub = {m: paper.cell(table, label, 0.7, m) for m in methods}
            shown = [fmt(s[m], paper=pub[m]) if s[m] else (f"– [{pub[m][0]:.2f}]" if pub[m] else "–") for m in methods]
            rows.append(f"| {label} | " + " | ".join(shown) + " |")
        lines += [f"{name} on the medium datasets, 2 missing dims, rate 0.7 (block): final score mean ± std over "
                  f"seeds (n), the paper's Table {table} number (D4RL's 1M-row files) in square brackets ('–' = not in this run).",
                  ""] + rows + [""]
    return lines


def missing_section(cells):
    bad = [c for c in cells if c["status"] != "done"]
    lines = ["## Missing cells", ""]
    if not bad:
        return lines + ["Every cell of the run is done."]
    lines += ["| Cell | Status | Dataset | Method | Agent | Dims | Rate | Seed | Error |", "|---|---|---|---|---|---|---|---|---|"]
    for c in bad:
        dims = ";".join(map(str, c["dims"]))
        rate = "" if c["rate"] is None else f"{c['rate']:g}"
        error = c["error"].replace("|", "\\|") or "–"
        lines.append(f"| `{c['cell']}` | {c['status']} | {c['label']} | {c['method']} | {c['agent'] or '–'} | "
                     f"{dims} | {rate} | {'–' if c['seed'] is None else c['seed']} | {error} |")
    return lines


def write_text(path, lines):
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)


def shards_section(runs):
    """What was merged, and every cell two run folders finished with different settings or results."""
    if len(runs.folders) == 1:
        return []
    lines = ["## Shards", "", f"Merged by cell id from {len(runs.folders)} run folders: " +
             ", ".join(f"`{f}`" for f in runs.folders) + f" ({len(runs.cells)} cells). A cell two folders both "
             "finished must agree bit for bit (results.json's exact values, else results.csv's text).", ""]
    if not runs.differences:
        return lines + ["Every cell held by two folders agrees.", ""]
    cells = sorted({d.cell for d in runs.differences})
    lines += [f"**{len(cells)} cell(s) differ between folders**; the first folder's copy is reported:", "",
              "| Cell | Column | First | Second | First folder | Second folder |", "|---|---|---|---|---|---|"]
    lines += [f"| `{d.cell}` | {d.column} | {d.first} | {d.second} | `{d.first_run}` | `{d.second_run}` |"
              for d in runs.differences]
    return lines + [""]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", metavar="RUN",
                        help="run folders (with results.csv): shards of one grid are merged by cell id")
    parser.add_argument("--out", help="report folder (default FIRST_RUN/report)")
    parser.add_argument("--bin", default=os.path.join(os.path.dirname(HERE), "build", "bin"),
                        help="the build's tool folder, for dcor_matrix (default <repo>/build/bin)")
    args = parser.parse_args()
    try:
        runs = load_runs(args.runs)
    except ReadError as error:
        fail(str(error))
    cells, meta = runs.cells, runs.meta
    paper = Paper(os.path.join(HERE, "paper_results.json"), cells)
    out = args.out or os.path.join(args.runs[0], "report")
    os.makedirs(out, exist_ok=True)
    done = sum(c["status"] == "done" for c in cells)
    name = meta.get("experiment") or " + ".join(os.path.basename(os.path.abspath(r)) for r in args.runs)
    lines = [f"# Experiment report: {name}", "",
             f"{len(cells)} cells, {done} done, {len(cells) - done} missing (failed / blocked / pending). "
             f"Commit {meta.get('commit') or ', '.join(sorted({c['commit'] for c in cells if c['commit']})) or '?'}"
             + (f", wall time {meta['wall_seconds'] / 3600:.2f} h" if meta.get("wall_seconds") else "") + ". "
             f"Agent updates per cell: {', '.join(sorted({str(c['steps']) for c in cells if c['steps']})) or '–'}.",
             "", "Paper numbers: scripts/paper_results.json (transcribed from the paper's Tables 1–4).", ""]
    if runs.differences:
        lines += [f"**Warning: {len({d.cell for d in runs.differences})} cell(s) differ between the run folders "
                  "(see Shards).**", ""]
    lines += shards_section(runs)
    lines += tables_section(cells, paper)
    aggregates = aggregate_rows(cells)
    lines += aggregates_section(aggregates)
    at_07 = lambda c: c["dim_count"] == 2 and c["rate"] == 0.7 and c["pattern"] == "block"
    figures = [("Fig. 2: TD3+BC score vs missing rate, halfcheetah-medium, 2 and 3 dims", "fig2_score_vs_rate.png",
                lambda p, d: fig2(cells, paper, p, d),
                lambda c: c["agent"] == "td3bc" and c["name"] == "halfcheetah-medium" and
                (c["method"] == "oracle" or c["method"] in ("zero", "corimp", "corimp_ctx") and c["dim_count"] in (2, 3))),
               ("Fig. 5: distance correlation of the action dims, medium datasets", "fig5_dcor.png",
                lambda p, d: fig5(cells, os.path.join(args.bin, "dcor_matrix"), out, p, d), None),
               ("Fig. 6: score vs missing rate and vs missing dims, per dataset", "fig6_score_vs_rate_dims.png",
                lambda p, d: fig6(cells, paper, p, d), lambda c: c["agent"] and c["method"] in ("zero", "corimp")),
               ("Fig. 7: imputation RMSE per method", "fig7_rmse_box.png", lambda p, d: fig7(cells, p, d),
                lambda c: c["method"] in IMPUTERS),
               ("Fig. 8: scores at 2 dims / rate 0.7", "fig8_bars.png", lambda p, d: fig8(cells, paper, p, d),
                lambda c: c["agent"] and (at_07(c) or c["method"] == "oracle")),
               ("Fig. 9: PCA of imputed walker2d-medium actions, 2 dims / rate 0.7", "fig9_pca.png",
                lambda p, d: fig9(cells, p, d), lambda c: c["name"] == "walker2d-medium" and at_07(c)),
               ("Fig. 10: learning curves at 2 dims / rate 0.7", "fig10_learning_curves.png",
                lambda p, d: fig10(cells, p, d, os.path.join(out, "curves.csv")),
                lambda c: c["agent"] and (at_07(c) or c["method"] == "oracle"))]
    plotted = {}
    for title, file, draw, wanted in figures:
        drawn = defaultdict(int)
        drawn["placeholder"] = None
        note = draw(os.path.join(out, file), drawn)
        plotted[file] = dict(drawn)
        lines += [f"## {title}", "", f"![{file}]({file})", "", note + ".", ""]
        if wanted:
            lines += [missing_line(unfinished(cells, wanted)), ""]
    lines += missing_section(cells)
    write_text(os.path.join(out, "report.md"), lines)
    write_text(os.path.join(out, "headline.md"), headline(cells, paper))
    report = {"runs": [os.path.abspath(r) for r in args.runs], "cells": len(cells), "done": done,
              "figures": plotted, "aggregates": aggregates_json(aggregates),
              "differences": [d._asdict() for d in runs.differences]}
    write_text(os.path.join(out, "report.json"), [json.dumps(report, indent=1)])
    print(f"wrote {out}/report.md, headline.md, report.json and {len(figures)} figures ({len(cells)} cells, "
          f"{done} done)")
    if runs.differences:
        print(f"experiment_report: error: {len({d.cell for d in runs.differences})} cell(s) differ between the run "
              f"folders, first {runs.differences[0].cell} ({runs.differences[0].column}); see {out}/report.md",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
