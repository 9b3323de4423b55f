#!/usr/bin/python3
"""The report of an experiment run: the paper's Tables 1-4 and Figures 2, 5-9 from the run's results.

    scripts/experiment_report.py RUN_DIR [--out RUN_DIR/report] [--bin BUILD/bin]

Reads RUN_DIR/results.csv (one row per cell; results.json adds the run's name) and writes report.md,
headline.md and the PNGs fig2_score_vs_rate, fig5_dcor, fig6_score_vs_rate_dims, fig7_rmse_box, fig8_bars,
fig9_pca into --out. Scores are mean ± std (numpy's, ddof=0) over seeds of each cell's final score; the
paper's published number (scripts/paper_results.json) sits in brackets next to ours wherever the run
holds that cell. Every table and figure shows only what the run holds and names the cells it misses;
a figure with nothing to show is still written, saying so. Fig. 5 runs BIN/dcor_matrix on the datasets."""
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

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = ("cell,grid,env,quality,dataset,dim_count,dims,rate,pattern,method,agent,seed,steps,status,error,rmse,"
           "rmse_per_dim,missing_entries,impute_seconds,final_score,best_score,train_hours,dataset_file,"
           "corrupted_file,imputed_file,agent_dir,commit,version").split(",")
NUMBERS = {"dim_count": int, "seed": int, "steps": int, "missing_entries": int, "rate": float, "rmse": float,
           "impute_seconds": float, "final_score": float, "best_score": float, "train_hours": float}
METHODS = ["oracle", "zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "corimp_seq",
           "discard"]
# what competes for bold: not oracle or discard
IMPUTERS = ["zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "corimp_seq"]
LABEL = {"oracle": "Oracle", "zero": "Zero", "mean": "Mean", "hold_last": "Hold-last", "interpolate": "Interp.",
         "mice": "LR", "knn": "KNN", "corimp": "CORIMP", "corimp_ctx": "CORIMP-ctx", "corimp_seq": "CORIMP-seq",
         "discard": "Discard"}
COLOR = {"oracle": "black", "zero": "tab:blue", "mean": "tab:green", "hold_last": "tab:olive", "interpolate": "tab:cyan",
         "mice": "tab:purple", "knn": "tab:orange", "corimp": "tab:red", "corimp_ctx": "tab:brown",
         "corimp_seq": "tab:pink", "discard": "tab:gray"}
ENVS = ["halfcheetah", "walker2d", "hopper"]  # the paper's row order
QUALITIES = ["medium", "medium-expert", "expert", "random"]
D4RL_ROWS = 1000000  # rows per policy of D4RL's datasets (medium-expert: two such halves)
AGENT_NAME = {"td3bc": "TD3+BC", "iql": "IQL"}
# Table number -> (agent, what varies, the fixed setting), as in the paper.
TABLES = {1: ("td3bc", "rate", ("dim_count", 2)), 2: ("iql", "rate", ("dim_count", 2)),
          3: ("td3bc", "dim_count", ("rate", 0.5)), 4: ("iql", "dim_count", ("rate", 0.5))}


def fail(message):
    raise SystemExit(f"experiment_report: error: {message}")


# ---- reading the run ----

def parse_row(row, line, path):
    cell = dict(row)
    for name, kind in NUMBERS.items():
        text = row[name].strip()
        try:
            cell[name] = kind(float(text)) if text else None
        except ValueError:
            fail(f"{path} line {line}: column '{name}': '{text}' is not a number")
    if cell["rate"] is not None:
        cell["rate"] = round(cell["rate"], 6)  # "0.7" and "0.70000001" are the same grid point
    cell["dims"] = [int(d) for d in row["dims"].split(";") if d.strip()]
    cell["rmse_per_dim"] = [float(v) for v in row["rmse_per_dim"].split(";") if v.strip()]
    # Only D4RL-sized make_dataset data is the paper's dataset; rosbag-recorded data and other sizes are
    # datasets of their own: they never share a row (or a paper number) with it.
    cell["label"] = f"{row['env']}-{row['quality']}"
    size = row.get("dataset_size", "").strip()
    if row["dataset"] == "rosbag":
        cell["label"] += " (rosbag)"
    elif row["dataset"] == "make_dataset" and size and int(float(size)) != D4RL_ROWS:
        cell["label"] += f" ({int(float(size)):,} rows)"
    elif row["dataset"] == "file":
        cell["label"] += f" ({os.path.basename(row['dataset_file'])})"
    cell["scored"] = row["status"] == "done" and bool(row["agent"]) and cell["final_score"] is not None
    return cell


def load_cells(run):
    path = os.path.join(run, "results.csv")
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if not reader.fieldnames:
            fail(f"{path}: empty, expected a header line")
        for name in COLUMNS:
            if name not in reader.fieldnames:
                fail(f"{path}: no column '{name}'")
        return [parse_row(row, line, path) for line, row in enumerate(reader, start=2)]


def load_meta(run):
    path = os.path.join(run, "results.json")
    if not os.path.isfile(path):
        return {}
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as error:
        fail(f"{path}: not JSON ({error})")


def stats(values):
    return (float(np.mean(values)), float(np.std(values)), len(values)) if values else None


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
    """Tables 1-4 as transcribed in paper_results.json; lookups by our table number, dataset label, row."""

    def __init__(self, path):
        with open(path) as f:
            self.tables = json.load(f)["tables"]

    def row(self, table, label, x):
        t = self.tables[str(table)]
        return next((r for r in t["rows"] if r["dataset"] == label and r[t["vary"]] == x), None)

    def cell(self, table, label, x, method):
        if method == "oracle":
            return self.tables[str(table)]["oracle"].get(label)
        row = self.row(table, label, x)
        return row.get(method) if row else None

    def series(self, table, label, method, xs=None):
        """(x, mean) points of one method over a table's varying axis, for the figures."""
        t = self.tables[str(table)]
        rows = [r for r in t["rows"] if r["dataset"] == label and (xs is None or r[t["vary"]] in xs)]
        return [(r[t["vary"]], r[method][0]) for r in rows if r.get(method) and r[method][0] is not None]


def fmt(s, bold=False, paper=None):
    # one seed has no spread to show
    text = "–" if s is None else f"{s[0]:.2f}" if s[2] == 1 else f"{s[0]:.2f} ± {s[1]:.2f}"
    if bold and s is not None:
        text = f"**{text}**"
    if s is not None and paper is not None:
        text += f" ({paper[0]:.2f})"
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
                    rel += f" ({published_rel['rel']:.2f}%)"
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
           "Ours first, the paper's published mean in brackets where the run holds that cell. Bold: the best "
           "imputer of the row (Zero, Mean, LR, KNN, CORIMP, CORIMP-ctx; not Oracle or Discard). Rel. % = "
           "method / Oracle · 100 (the paper's definition), the paper's CORIMP Rel. in brackets. LR is MICE "
           "(BayesianRidge), as in the paper.", ""]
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


# ---- figures ----

def save(figure, path):
    figure.tight_layout()
    temporary = path + ".tmp"  # renamed at the end: a failed run leaves no half-written PNG
    figure.savefig(temporary, dpi=110, format="png")
    plt.close(figure)
    os.replace(temporary, path)


def placeholder(path, title, message):
    figure, axes = plt.subplots(figsize=(6, 2.5))
    axes.axis("off")
    axes.text(0.5, 0.5, f"{title}\n\n{message}", ha="center", va="center", wrap=True)
    save(figure, path)


def errorline(axes, groups, dataset, method, dim, xs_from, **style):
    """One method's mean ± std over the seeds along rate (xs_from='rate') or dim count."""
    points = sorted((k[3] if xs_from == "rate" else k[2], stats(v)) for k, v in groups.items()
                    if k[0] == dataset and k[1] == method and (k[2] == dim if xs_from == "rate" else k[3] == dim))
    if points:
        axes.errorbar([p[0] for p in points], [p[1][0] for p in points], yerr=[p[1][1] for p in points],
                      capsize=2, **style)
    return bool(points)


def fig2(cells, paper, path):
    """Score vs rate on halfcheetah-medium with TD3+BC, 2 and 3 dropped dims: oracle, zero, CORIMP."""
    groups = score_groups(cells, agent="td3bc", pattern="block")
    oracle = oracle_scores(cells, "td3bc").get("halfcheetah-medium")
    figure, panels = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    drawn = False
    for axes, dims in zip(panels, (2, 3)):
        if oracle:
            axes.axhspan(oracle[0] - oracle[1], oracle[0] + oracle[1], color="black", alpha=0.1)
            axes.axhline(oracle[0], color="black", label="Oracle")
            axes.axhline(paper.cell(1, "halfcheetah-medium", None, "oracle")[0], ls=":", color="black",
                         alpha=0.6, label="paper Oracle")
        table = 1 if dims == 2 else 3  # at 3 dims the paper publishes rate 0.5 only (Table 3)
        for method in ("zero", "corimp", "corimp_ctx"):
            ours = errorline(axes, groups, "halfcheetah-medium", method, dims, "rate", color=COLOR[method],
                             marker="o", label=LABEL[method] + (" (Missing)" if method == "zero" else ""))
            drawn |= ours
            pts = paper.series(table, "halfcheetah-medium", method, [3] if dims == 3 else None) if ours else []
            pts = [(0.5, y) for _, y in pts] if dims == 3 else pts
            if pts:  # the paper's curve goes next to ours only
                axes.plot([p[0] for p in pts], [p[1] for p in pts], ":", marker="x", color=COLOR[method],
                          alpha=0.6, label=f"paper {LABEL[method]}")
        axes.set(title=f"TD3+BC, halfcheetah-medium, {dims} missing dims", xlabel="missing rate",
                 ylabel="normalised score", xlim=(0, 1))
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7)
    if not drawn and not oracle:
        plt.close(figure)
        placeholder(path, "Fig. 2", "no TD3+BC halfcheetah-medium cells in this run")
        return "no TD3+BC halfcheetah-medium cells in this run (placeholder image)"
    save(figure, path)
    return "ours solid with std bars over seeds, the paper's dotted (Table 1; at 3 dims Table 3's rate 0.5)"


def dcor(binary, file, work):
    out = os.path.join(work, f"dcor_{os.path.basename(file)}.csv")
    result = subprocess.run([binary, file, "--csv", out, "--max-rows", "20000"], capture_output=True, text=True)
    if result.returncode != 0:
        return None, (result.stderr.strip().splitlines() or ["dcor_matrix failed"])[-1]
    return np.loadtxt(out, delimiter=",", ndmin=2), None


def fig5(cells, binary, out, path):
    """Distance correlation between the action dims of the three medium datasets (paper Fig. 5)."""
    figure, panels = plt.subplots(1, 3, figsize=(13, 4))
    notes = []
    for axes, env in zip(panels, ("halfcheetah", "walker2d", "hopper")):
        files = sorted({c["dataset_file"] for c in cells if c["env"] == env and c["quality"] == "medium"
                        and c["dataset"] == "make_dataset" and c["dataset_file"]})
        file = next((f for f in files if os.path.isfile(f)), None)
        matrix, why = (None, "no dataset file in the run" if not files else f"{files[0]}: no such file")
        if file and not os.path.isfile(binary):
            why = f"{binary}: no such tool (pass --bin)"
        elif file:
            matrix, why = dcor(binary, file, out)
        axes.set_title(f"{env}-medium")
        if matrix is None:
            axes.axis("off")
            axes.text(0.5, 0.5, why, ha="center", va="center", wrap=True, fontsize=8)
            notes.append(f"{env}-medium skipped: {why}")
            continue
        image = axes.imshow(matrix, vmin=0, vmax=1, cmap="viridis")
        for (i, j), v in np.ndenumerate(matrix):
            axes.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=7, color="white" if v < 0.6 else "black")
        axes.set(xlabel="action dim", ylabel="action dim", xticks=range(len(matrix)), yticks=range(len(matrix)))
        figure.colorbar(image, ax=axes, fraction=0.046)
    save(figure, path)
    return "; ".join(notes) or "dcor_matrix over the first 20000 complete rows of each file"


def fig6(cells, paper, path):
    """Sensitivity: zero-filled (the paper's "missing") and CORIMP scores vs rate at 2 dims and vs dims at 0.5."""
    qualities = [q for q in QUALITIES if any(c["scored"] and c["quality"] == q for c in cells)]
    if not qualities:
        placeholder(path, "Fig. 6", "no scored cells in this run")
        return "no scored cells in this run (placeholder image)"
    rows = [("td3bc", "rate"), ("iql", "rate"), ("td3bc", "dim_count"), ("iql", "dim_count")]
    figure, panels = plt.subplots(4, len(qualities), figsize=(5 * len(qualities), 13), squeeze=False)
    for (agent, vary), line in zip(rows, panels):
        groups = score_groups(cells, agent=agent, pattern="block", dataset="make_dataset")
        table = {("td3bc", "rate"): 1, ("iql", "rate"): 2, ("td3bc", "dim_count"): 3, ("iql", "dim_count"): 4}
        for axes, quality in zip(line, qualities):
            for env, color in zip(ENVS, ("tab:blue", "tab:green", "tab:red")):
                label = f"{env}-{quality}"
                ours = [errorline(axes, groups, label, method, 2 if vary == "rate" else 0.5, vary, color=color,
                                  ls=ls, marker="o", label=f"{env} {LABEL[method]}")
                        for method, ls in (("zero", "-"), ("corimp", "--"))]
                pts = paper.series(table[(agent, vary)], label, "zero") if ours[0] else []
                if pts:
                    axes.plot(*zip(*pts), ":", marker="x", color=color, alpha=0.5, label=f"{env} paper Zero")
            axes.set(title=f"{AGENT_NAME[agent]}, {quality}", ylabel="normalised score",
                     xlabel="missing rate (2 dims)" if vary == "rate" else "missing dims (rate 0.5)")
            axes.grid(alpha=0.3)
            axes.legend(fontsize=6)
    save(figure, path)
    return "solid: zero-filled (the paper's sensitivity curves), dashed: CORIMP, dotted: the paper's Zero"


def fig7(cells, path):
    """RMSE over the dropped entries, one box per method and rate, over every variant (dims, seed, ...) held."""
    variants = {}
    for c in cells:  # an RMSE-only cell and the trained cells on the same imputed data are one variant
        if c["status"] == "done" and c["rmse"] is not None and c["method"] in IMPUTERS:
            variants[(c["label"], tuple(c["dims"]), c["rate"], c["pattern"], c["method"], c["seed"])] = c["rmse"]
    if not variants:
        placeholder(path, "Fig. 7", "no cell with an RMSE in this run")
        return "no cell with an RMSE in this run (placeholder image)"
    labels = label_order({k[0] for k in variants})
    figure, panels = plt.subplots(len(labels), 1, figsize=(11, 3.2 * len(labels)), squeeze=False)
    methods = [m for m in IMPUTERS if any(k[4] == m for k in variants)]
    width = 0.8 / len(methods)
    for axes, label in zip(panels[:, 0], labels):
        rates = sorted({k[2] for k in variants if k[0] == label})
        for i, method in enumerate(methods):
            data = [[v for k, v in variants.items() if k[0] == label and k[2] == r and k[4] == method] for r in rates]
            spots = [j + (i - (len(methods) - 1) / 2) * width for j, d in enumerate(data) if d]
            if spots:
                box = axes.boxplot([d for d in data if d], positions=spots, widths=width * 0.9, patch_artist=True,
                                   medianprops={"color": "black"})
                for patch in box["boxes"]:
                    patch.set(facecolor=COLOR[method], alpha=0.6)
            axes.plot([], [], color=COLOR[method], lw=6, alpha=0.6, label=LABEL[method])
        axes.set_xticks(range(len(rates)), [f"{r:g}" for r in rates])
        count = sum(1 for k in variants if k[0] == label)
        axes.set(title=f"{label}: {count} imputed variants", xlabel="missing rate", ylabel="RMSE")
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7, ncol=len(methods))
    save(figure, path)
    return f"{len(variants)} (dataset, dims, rate, pattern, method, seed) variants"


def fig8(cells, paper, path):
    """Bars at 2 dims / rate 0.7 per dataset and agent; the paper's numbers (Tables 1, 2 mr=0.7) as ticks."""
    agents = [a for a in ("td3bc", "iql") if any(c["scored"] and c["agent"] == a for c in cells)]
    if not agents:
        placeholder(path, "Fig. 8", "no scored cells in this run")
        return "no scored cells in this run (placeholder image)"
    figure, panels = plt.subplots(len(agents), 1, figsize=(12, 4 * len(agents)), squeeze=False)
    drawn = False
    for axes, agent in zip(panels[:, 0], agents):
        groups = score_groups(cells, agent=agent, pattern="block", dim_count=2, rate=0.7)
        oracles = oracle_scores(cells, agent)
        labels = label_order({k[0] for k in groups})
        methods = [m for m in METHODS if m == "oracle" or any(k[1] == m for k in groups)]
        width = 0.8 / max(len(methods), 1)
        painted = False
        for i, method in enumerate(methods):
            for j, label in enumerate(labels):
                s = oracles.get(label) if method == "oracle" else stats(groups.get((label, method, 2, 0.7), []))
                x = j + (i - (len(methods) - 1) / 2) * width
                if s:
                    drawn = True
                    axes.bar(x, s[0], width, yerr=s[1], color=COLOR[method], capsize=2,
                             label=LABEL[method] if j == 0 else None)
                pub = paper.cell(1 if agent == "td3bc" else 2, label, 0.7, method)
                if s and pub:
                    axes.plot(x, pub[0], "D", mfc="white", mec="black", label="paper" if not painted else None)
                    painted = True
        axes.set_xticks(range(len(labels)), labels)
        axes.set(title=f"{AGENT_NAME[agent]}, 2 missing dims, rate 0.7", ylabel="normalised score")
        axes.grid(alpha=0.3, axis="y")
        axes.legend(fontsize=7, ncol=4)
    if not drawn:
        plt.close(figure)
        placeholder(path, "Fig. 8", "no scored cell at 2 dims / rate 0.7 in this run")
        return "no scored cell at 2 dims / rate 0.7 in this run (placeholder image)"
    save(figure, path)
    return "bars: ours, mean ± std over seeds; diamonds: the paper's (Table 1 / Table 2, mr = 0.7)"


def read_actions(path):
    with h5py.File(path, "r") as f:
        mask = f["action_mask"][:] if "action_mask" in f else None
        ends = f["timeouts"][:] | f["terminals"][:] if "timeouts" in f and "terminals" in f else None
        return f["actions"][:], mask, ends


def pca_segment(rows, mask, ends, length=300):
    """The first `length` rows of the first episode holding a missing row: where imputation shows."""
    starts = np.r_[0, np.flatnonzero(ends) + 1] if ends is not None else np.array([0])
    missing = np.flatnonzero((mask == 0).any(axis=1)) if mask is not None else []
    first = missing[0] if len(missing) else 0
    start = int(starts[starts <= first].max())
    stop = min([int(s) for s in starts if s > start] + [rows])
    return start, min(stop, start + length)


def fig9(cells, path):
    """PCA (fit on the truth segment) of each method's imputed walker2d-medium trajectory, 2 dims / rate 0.7."""
    candidates = [c for c in cells if c["env"] == "walker2d" and c["quality"] == "medium" and c["status"] == "done"
                  and c["dataset"] == "make_dataset" and c["pattern"] == "block" and c["dim_count"] == 2
                  and c["rate"] == 0.7 and c["method"] in IMPUTERS and c["imputed_file"]]
    present = [c for c in candidates if os.path.isfile(c["imputed_file"]) and os.path.isfile(c["dataset_file"])]
    if not present:
        why = "no walker2d-medium cell at 2 dims / rate 0.7" if not candidates else "its imputed files are gone"
        placeholder(path, "Fig. 9", why)
        return why + " (placeholder image)"
    seed = min(c["seed"] for c in present)  # one corruption: every method repaired the same dropped entries
    chosen = {}
    for c in present:
        if c["seed"] == seed:
            chosen.setdefault(c["method"], c)
    truth, _, ends = read_actions(chosen[next(iter(chosen))]["dataset_file"])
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
    figure, axes = plt.subplots(figsize=(7, 6))
    p = project(truth)
    axes.plot(p[:, 0], p[:, 1], color="gray", lw=6, alpha=0.35, label="truth")
    skipped = []
    for method in [m for m in IMPUTERS if m in imputed]:
        actions = imputed[method][0]
        if actions.shape != truth.shape:
            skipped.append(f"{method} (shape {actions.shape} vs truth {truth.shape})")
            continue
        q = project(actions)
        axes.plot(q[:, 0], q[:, 1], color=COLOR[method], lw=1, label=LABEL[method])
        axes.plot(q[0, 0], q[0, 1], "o", color=COLOR[method], ms=7)
    axes.set(title=f"walker2d-medium, 2 dims / rate 0.7, seed {seed}: rows {start}–{stop - 1}",
             xlabel="PC1 (truth)", ylabel="PC2 (truth)")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    save(figure, path)
    return f"rows {start}–{stop - 1} of seed {seed}; circles mark the start" + \
        (f"; skipped {', '.join(skipped)}" if skipped else "")


# ---- report.md, headline.md ----

def headline(cells, paper):
    """Per agent and medium dataset of the run: every method's score at 2 dims / rate 0.7, ours (the paper's
    Table 1 / Table 2 number in brackets). The paper's numbers are for D4RL's 1M-row files: a dataset of
    another size gets them too, its row label saying what it is."""
    lines = []
    for table, agent, name in ((1, "td3bc", "TD3+BC"), (2, "iql", "IQL")):
        groups = score_groups(cells, agent=agent, pattern="block", dim_count=2, rate=0.7)
        oracles = oracle_scores(cells, agent)
        labels = {c["label"] for c in cells if c["agent"] == agent and c["quality"] == "medium"
                  and c["dataset"] == "make_dataset"}
        if table == 1:  # the paper's numbers for an env the run has no medium data of
            labels |= {f"{env}-medium" for env in ENVS if not any(l.startswith(env + "-medium") for l in labels)}
        if not labels:
            continue
        methods = [m for m in METHODS if table == 1 or m == "oracle" and oracles or any(k[1] == m for k in groups)]
        rows = ["| Dataset | " + " | ".join(LABEL[m] for m in methods) + " |", "|" + "---|" * (len(methods) + 1)]
        for label in label_order(labels):
            s = {m: oracles.get(label) if m == "oracle" else stats(groups.get((label, m, 2, 0.7), [])) for m in methods}
            pub = {m: paper.cell(table, label.split(" (")[0], 0.7, m) for m in methods}
            shown = [fmt(s[m], paper=pub[m]) if s[m] else (f"– ({pub[m][0]:.2f})" if pub[m] else "–") for m in methods]
            rows.append(f"| {label} | " + " | ".join(shown) + " |")
        lines += [f"{name} on the medium datasets, 2 missing dims, rate 0.7 (block): final score mean ± std over "
                  f"seeds, the paper's Table {table} number (D4RL's 1M-row files) in brackets ('–' = not in this run).",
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


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", help="the experiment's run folder (with results.csv)")
    parser.add_argument("--out", help="report folder (default RUN/report)")
    parser.add_argument("--bin", default=os.path.join(os.path.dirname(HERE), "build", "bin"),
                        help="the build's tool folder, for dcor_matrix (default <repo>/build/bin)")
    args = parser.parse_args()
    cells = load_cells(args.run)
    meta = load_meta(args.run)
    paper = Paper(os.path.join(HERE, "paper_results.json"))
    out = args.out or os.path.join(args.run, "report")
    os.makedirs(out, exist_ok=True)
    done = sum(c["status"] == "done" for c in cells)
    lines = [f"# Experiment report: {meta.get('experiment') or os.path.basename(os.path.abspath(args.run))}", "",
             f"{len(cells)} cells, {done} done, {len(cells) - done} missing (failed / blocked / pending). "
             f"Commit {meta.get('commit') or ', '.join(sorted({c['commit'] for c in cells if c['commit']})) or '?'}"
             + (f", wall time {meta['wall_seconds'] / 3600:.2f} h" if meta.get("wall_seconds") else "") + ". "
             f"Agent updates per cell: {', '.join(sorted({str(c['steps']) for c in cells if c['steps']})) or '–'}.",
             "", "Paper numbers: scripts/paper_results.json (transcribed from the paper's Tables 1–4).", ""]
    lines += tables_section(cells, paper)
    at_07 = lambda c: c["dim_count"] == 2 and c["rate"] == 0.7 and c["pattern"] == "block"
    figures = [("Fig. 2: TD3+BC score vs missing rate, halfcheetah-medium, 2 and 3 dims", "fig2_score_vs_rate.png",
                lambda p: fig2(cells, paper, p),
                lambda c: c["agent"] == "td3bc" and c["label"] == "halfcheetah-medium" and
                (c["method"] == "oracle" or c["method"] in ("zero", "corimp", "corimp_ctx") and c["dim_count"] in (2, 3))),
               ("Fig. 5: distance correlation of the action dims, medium datasets", "fig5_dcor.png",
                lambda p: fig5(cells, os.path.join(args.bin, "dcor_matrix"), out, p), None),
               ("Fig. 6: score vs missing rate and vs missing dims, per dataset", "fig6_score_vs_rate_dims.png",
                lambda p: fig6(cells, paper, p), lambda c: c["agent"] and c["method"] in ("zero", "corimp")),
               ("Fig. 7: imputation RMSE per method", "fig7_rmse_box.png", lambda p: fig7(cells, p),
                lambda c: c["method"] in IMPUTERS),
               ("Fig. 8: scores at 2 dims / rate 0.7", "fig8_bars.png", lambda p: fig8(cells, paper, p),
                lambda c: c["agent"] and (at_07(c) or c["method"] == "oracle")),
               ("Fig. 9: PCA of imputed walker2d-medium actions, 2 dims / rate 0.7", "fig9_pca.png",
                lambda p: fig9(cells, p), lambda c: c["label"] == "walker2d-medium" and at_07(c))]
    for title, name, draw, wanted in figures:
        note = draw(os.path.join(out, name))
        lines += [f"## {title}", "", f"![{name}]({name})", "", note + ".", ""]
        if wanted:
            lines += [missing_line(unfinished(cells, wanted)), ""]
    lines += missing_section(cells)
    write_text(os.path.join(out, "report.md"), lines)
    write_text(os.path.join(out, "headline.md"), headline(cells, paper))
    print(f"wrote {out}/report.md, headline.md and {len(figures)} figures ({len(cells)} cells, {done} done)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
