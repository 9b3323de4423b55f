#!/usr/bin/env python3
"""scripts/experiment_report.py on small synthetic runs: the tables' mean ± std and seed count over seeds,
the best imputer in bold, Rel. % against the oracle, the paper's numbers next to ours, the missing cells
listed; on a table of several seeds and dataset sizes (200k-row cells among them) every figure draws
exactly the points / bars / boxes / panels of the cells it is about (report.json, counted by hand below:
a blank or wrongly filtered figure fails); the IQM, its bootstrap interval and percent of oracle against
numpy / scipy; shards merged and a cell that differs between folders named; a two-cell smoke run still
gives every file; a missing or malformed results.csv is one line on stderr and exit 1. And the reports committed
under docs/results: every figure drew something, or (in a one-seed history folder whose run kept no repaired files
or curves) says which files are gone."""
import csv
import glob
import importlib.util
import json
import os
import re
import shutil

import h5py
import numpy as np

import check_lib
from check_lib import PYTHON, check, parse_arguments, path_in

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "experiment_report.py")
COLUMNS = ("cell,grid,env,quality,dataset,dataset_size,dim_count,dims,rate,pattern,method,agent,seed,steps,status,"
           "error,rmse,rmse_per_dim,missing_entries,impute_seconds,final_score,best_score,train_hours,dataset_file,"
           "corrupted_file,imputed_file,agent_dir,commit,version").split(",")
FIGURES = ["fig2_score_vs_rate.png", "fig5_dcor.png", "fig6_score_vs_rate_dims.png", "fig7_rmse_box.png",
           "fig8_bars.png", "fig9_pca.png", "fig10_learning_curves.png"]
PNG = b"\x89PNG\r\n\x1a\n"


def write_dataset(path, act_dim, n=400, episode=100, seed=0):
    """A D4RL-layout file whose first action dim drives the others, so dcor has something to find."""
    rng = np.random.default_rng(seed)
    base = np.sin(np.arange(n) / 7.0)[:, None]
    actions = np.tanh(base * rng.uniform(0.5, 1.5, act_dim) + 0.3 * rng.standard_normal((n, act_dim)))
    obs = rng.standard_normal((n, 5)).astype(np.float32)
    timeouts = np.zeros(n, bool)
    timeouts[episode - 1::episode] = True
    with h5py.File(path, "w") as f:
        f["observations"] = obs
        f["actions"] = actions.astype(np.float32)
        f["rewards"] = rng.standard_normal(n).astype(np.float32)
        f["terminals"] = np.zeros(n, bool)
        f["timeouts"] = timeouts
        f["next_observations"] = np.roll(obs, -1, axis=0)
    return path, actions


def write_imputed(path, truth, dims, rate, fill, seed=0):
    """truth with `dims` dropped at `rate` (block) and repaired by `fill(row values)`; keeps the mask."""
    rng = np.random.default_rng(seed)
    mask = np.ones(truth.shape, np.uint8)
    rows = rng.random(len(truth)) < rate
    mask[np.ix_(rows, dims)] = 0
    repaired = truth.copy()
    repaired[mask == 0] = fill(truth[mask == 0])
    with h5py.File(path, "w") as f:
        f["actions"] = repaired.astype(np.float32)
        f["action_mask"] = mask
    return path


def cell(name, env, method, agent="td3bc", seed=0, dims=(0, 3), rate=0.7, status="done", error="", score=None,
         rmse=None, quality="medium", dataset_file="", imputed_file="", size=1000000):
    oracle = method == "oracle"
    return {"cell": name, "grid": "g", "env": env, "quality": quality, "dataset": "make_dataset", "dataset_size": size,
            "dim_count": "" if oracle else len(dims), "dims": "" if oracle else ";".join(map(str, dims)),
            "rate": "" if oracle else rate, "pattern": "block", "method": method, "agent": agent, "seed": seed,
            "steps": 1000 if agent else "", "status": status, "error": error,
            "rmse": "" if rmse is None else rmse, "rmse_per_dim": "" if rmse is None else f"{rmse};{rmse}",
            "missing_entries": 10, "impute_seconds": 0.5, "final_score": "" if score is None else score,
            "best_score": "" if score is None else score + 1, "train_hours": 0.1 if agent else "",
            "dataset_file": dataset_file, "corrupted_file": "", "imputed_file": imputed_file, "agent_dir": "",
            "commit": "abc123", "version": "0.1"}


def write_run(run, rows, exact=None):
    """results.csv rounds numbers to 8 digits, as run_experiment's does; results.json keeps `exact` (cell ->
    {column: value}) over them."""
    os.makedirs(run, exist_ok=True)
    rounded = [{k: f"{v:.8g}" if isinstance(v, float) else v for k, v in row.items()} for row in rows]
    with open(os.path.join(run, "results.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rounded)
    cells = [{**row, **(exact or {}).get(row["cell"], {})} for row in rows]
    with open(os.path.join(run, "results.json"), "w") as f:
        json.dump({"experiment": "synthetic", "commit": "abc123", "versions": {}, "wall_seconds": 7200,
                   "cells": cells}, f)


def report(*runs_and_flags, expect=0):
    return check_lib.run([PYTHON, SCRIPT, *runs_and_flags], expect)


def table_row(text, table, start):
    """The line of `table`'s markdown that starts with `start`."""
    section = text.split(f"### Table {table}:")[1].split("###")[0]
    line = next((l for l in section.splitlines() if l.startswith(start)), None)
    check(line, f"Table {table}: no row '{start}' in\n{section}")
    return [c.strip() for c in line.strip("|").split("|")]


def pm(values):
    return f"{np.mean(values):.2f} ± {np.std(values):.2f} (n={len(values)})"


def check_full(args, w):
    cheetah, _ = write_dataset(w("halfcheetah-medium.hdf5"), 6)
    hopper, _ = write_dataset(w("hopper-medium.hdf5"), 3, seed=1)
    walker, truth = write_dataset(w("walker2d-medium.hdf5"), 6, seed=2)
    mean_fill = truth.mean(axis=0)
    imputed = {"zero": write_imputed(w("walker-zero.hdf5"), truth, [1, 4], 0.7, lambda v: 0.0),
               "mean": write_imputed(w("walker-mean.hdf5"), truth, [1, 4], 0.7, lambda v: float(mean_fill[1])),
               "corimp": write_imputed(w("walker-corimp.hdf5"), truth, [1, 4], 0.7, lambda v: v * 0.9)}
    scores = {"oracle": [48.0, 50.0, 46.0], "zero": [5.0, 9.0], "knn": [40.0, 44.0], "corimp": [44.0, 46.0],
              "corimp_ctx": [45.5, 46.5]}
    rows = []
    for method, values in scores.items():
        for seed, score in enumerate(values):
            rows.append(cell(f"hc-{method}-s{seed}", "halfcheetah", method, seed=seed, score=score,
                             rmse=None if method == "oracle" else 0.1 * (seed + 1), dataset_file=cheetah))
    rows.append(cell("hc-mice-s0", "halfcheetah", "mice", status="failed", error="mice: singular matrix",
                     dataset_file=cheetah))
    rows.append(cell("hc-mean-s0", "halfcheetah", "mean", status="pending", dataset_file=cheetah))
    rows.append(cell("hc-iql-oracle", "halfcheetah", "oracle", agent="iql", score=47.0, dataset_file=cheetah))
    rows.append(cell("hc-iql-corimp", "halfcheetah", "corimp", agent="iql", score=44.0, rmse=0.2,
                     dataset_file=cheetah))
    for seed, score in enumerate([10.0, 14.0]):  # Table 3: rate 0.5, 3 dims
        rows.append(cell(f"hc-md3-zero-s{seed}", "halfcheetah", "zero", dims=(0, 1, 2), rate=0.5, seed=seed,
                         score=score, dataset_file=cheetah))
    rows.append(cell("hop-oracle", "hopper", "oracle", score=55.0, dataset_file=hopper))
    # Not the paper's protocol: burst masking, and data recorded through ROS. Their own rows, no paper number.
    burst = cell("hc-burst", "halfcheetah", "corimp", score=30.0, rmse=0.5, dataset_file=cheetah)
    rows.append({**burst, "pattern": "burst"})
    bag = cell("bag-corimp", "walker2d", "corimp", score=20.0, rmse=0.6, dataset_file=walker)
    rows.append({**bag, "dataset": "rosbag"})
    for method, path in imputed.items():  # RMSE-only cells: Fig. 7 and Fig. 9
        rows.append(cell(f"walker-{method}", "walker2d", method, agent="", dims=(1, 4), rmse=0.3,
                         dataset_file=walker, imputed_file=path))
    run = w("run")
    write_run(run, rows)
    result = report(run, "--bin", args.bin)
    out = os.path.join(run, "report")
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()

    # Table 1, halfcheetah-medium at rate 0.7: ours (paper), bold on the best imputer, Rel. % of both CORIMPs.
    row = table_row(text, 1, "| halfcheetah-medium | 0.7")
    head = table_row(text, 1, "| Dataset")
    col = dict(zip(head, row))
    check(col["Oracle"] == f"{pm(scores['oracle'])} [48.30]", col)
    check(col["Zero"] == f"{pm(scores['zero'])} [6.78]", col)
    check(col["KNN"] == f"{pm(scores['knn'])} [43.89]", col)
    check(col["CORIMP"] == f"{pm(scores['corimp'])} [45.02]", col)
    check(col["CORIMP-ctx"] == f"**{pm(scores['corimp_ctx'])}**", col)  # best of the imputers; no paper number
    check("LR" not in col and "Mean" not in col, f"methods without a scored cell get no column: {head}")
    oracle = np.mean(scores["oracle"])
    check(col["Rel. % CORIMP"] == f"{100 * np.mean(scores['corimp']) / oracle:.2f}% [93.21%]", col)
    check(col["Rel. % CORIMP-ctx"] == f"{100 * np.mean(scores['corimp_ctx']) / oracle:.2f}%", col)
    print("ok   Table 1 row:", " | ".join(row))
    # Table 2 (IQL) holds its own oracle; Table 3 (rate 0.5) the 3-dim row with Table 3's paper number.
    col2 = dict(zip(table_row(text, 2, "| Dataset"), table_row(text, 2, "| halfcheetah-medium | 0.7")))
    # one seed: the mean alone (no spread to show)
    check(col2["Oracle"] == "47.00 (one seed) [48.30]" and col2["CORIMP"] == "**44.00 (one seed)** [45.17]", col2)
    check(col2["Rel. % CORIMP"] == f"{100 * 44 / 47:.2f}% [93.52%]", col2)
    col3 = dict(zip(table_row(text, 3, "| Dataset"), table_row(text, 3, "| halfcheetah-medium | 3")))
    check(col3["Zero"] == "**12.00 ± 2.00 (n=2)** [17.02]" and col3["Oracle"] == f"{pm(scores['oracle'])} [48.30]",
          col3)
    check("No scored cells of this table" in text.split("### Table 4:")[1].split("###")[0], "Table 4 is not empty")
    bag = dict(zip(table_row(text, 1, "| Dataset"), table_row(text, 1, "| walker2d-medium (rosbag) | 0.7")))
    check(bag["CORIMP"] == "**20.00 (one seed)**" and bag["Oracle"] == "–", bag)
    burst = text.split("### Table 1 (burst masking):")[1].split("###")[0]
    check("| halfcheetah-medium | 0.7 | 48.00 ± 1.63 (n=3) | **30.00 (one seed)** | 62.50% |" in burst, burst)
    print("ok   Tables 2-3: IQL oracle and rate-0.5 dims rows with the paper's numbers; Table 4 says it is empty")

    # Missing cells: listed with their error, and named under the tables they belong to.
    missing = text.split("## Missing cells")[1]
    check(re.search(r"\| `hc-mice-s0` \| failed \|.*\| mice: singular matrix \|", missing), missing)
    check("| `hc-mean-s0` | pending |" in missing, missing)
    check("`hc-mice-s0` (failed)" in text.split("### Table 1:")[1].split("###")[0], "Table 1 misses hc-mice-s0")
    print("ok   missing cells listed with their errors")

    with open(os.path.join(out, "headline.md")) as f:
        headline = f.read()
    line = next(l for l in headline.splitlines() if l.startswith("| halfcheetah-medium"))
    check(f"{pm(scores['corimp'])} [45.02]" in line and "– [40.93]" in line, line)  # LR: paper only
    print("ok   headline:", line)

    for name in FIGURES:
        with open(os.path.join(out, name), "rb") as f:
            check(f.read(8) == PNG, name)
        check(f"![{name}]({name})" in text, name)
    dcor = np.loadtxt(os.path.join(out, "dcor_hopper-medium.hdf5.csv"), delimiter=",")
    check(dcor.shape == (3, 3) and np.allclose(np.diag(dcor), 1.0), dcor)
    fig5 = text.split("## Fig. 5")[1].split("## ")[0]
    check("skipped" not in fig5, f"all three medium files exist: {fig5}")
    fig9 = text.split("## Fig. 9")[1].split("## ")[0]
    check("placeholder" not in fig9 and "of walker2d-medium, seed 0" in fig9, fig9)
    print("ok   every figure written; dcor_matrix ran on the three medium files; Fig. 9 from the imputed files")
    return result


def drawn(out):
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)["figures"]


def expect_drawn(figures, name, **counts):
    got = {k: v for k, v in figures[name].items() if k != "placeholder"}
    check(figures[name]["placeholder"] is None, f"{name} is a placeholder: {figures[name]['placeholder']}")
    check(got == counts, f"{name} drew {got}, expected {counts}")
    print(f"ok   {name}: {counts}")


def check_figures(args, w):
    """Several seeds and dataset sizes (200k, 1M, 50k rows; walker2d-medium at two sizes): every figure draws
    exactly the cells it is about. The counts are worked out by hand in the comments."""
    cheetah, _ = write_dataset(w("fig-halfcheetah.hdf5"), 6)
    hopper, _ = write_dataset(w("fig-hopper.hdf5"), 3, seed=1)
    walker, truth = write_dataset(w("fig-walker.hdf5"), 6, seed=2)
    rows = []

    def add(prefix, env, method, seeds, size, file, agent="td3bc", dims=(1, 2), rate=0.7, base=30.0, **extra):
        for seed in seeds:
            rows.append(cell(f"{prefix}-{method}-{agent or 'rmse'}-d{len(dims)}-p{rate}-s{seed}", env, method,
                             agent=agent, seed=seed, dims=dims, rate=rate, size=size, dataset_file=file,
                             score=None if not agent else base + seed, rmse=None if method == "oracle" else
                             0.1 + 0.01 * seed + 0.001 * len(dims), **extra))

    # halfcheetah-medium, 200k rows (the label bug's cells), TD3+BC, 3 seeds
    add("hc", "halfcheetah", "oracle", range(3), 200000, cheetah, base=40.0)
    for method in ("zero", "corimp", "corimp_ctx"):
        for rate in (0.3, 0.7):
            add("hc", "halfcheetah", method, range(3), 200000, cheetah, rate=rate)
        if method != "corimp_ctx":
            add("hc", "halfcheetah", method, range(3), 200000, cheetah, dims=(1, 2, 3))
    add("hc", "halfcheetah", "knn", range(3), 200000, cheetah)
    # walker2d-medium, D4RL's size: TD3+BC 2 seeds; IQL one seed
    add("wk", "walker2d", "oracle", range(2), 1000000, walker, base=60.0)
    add("wk", "walker2d", "zero", range(2), 1000000, walker, base=10.0)
    add("wk", "walker2d", "corimp", range(2), 1000000, walker, base=50.0)
    add("wk", "walker2d", "oracle", [0], 1000000, walker, agent="iql", base=70.0)
    add("wk", "walker2d", "corimp", [0], 1000000, walker, agent="iql", base=55.0)
    # hopper-medium, 50k rows: 2 dims / rate 0.7 and rate 0.5 over 1 and 2 dims, 3 seeds
    add("hop", "hopper", "oracle", range(3), 50000, hopper, base=45.0)
    add("hop", "hopper", "zero", range(3), 50000, hopper, dims=(1, 2))
    for dims in ((1,), (1, 2)):
        add("hop", "hopper", "zero", range(3), 50000, hopper, dims=dims, rate=0.5)
    # walker2d-medium, 200k rows: RMSE-only repairs with their files (Fig. 9), 2 seeds
    for method, fill in (("zero", lambda v: 0.0), ("mean", lambda v: 0.1), ("corimp", lambda v: v * 0.9)):
        for seed in range(2):
            path = write_imputed(w(f"fig-walker-{method}-s{seed}.hdf5"), truth, [1, 2], 0.7, fill, seed=seed)
            add("wk200", "walker2d", method, [seed], 200000, walker, agent="", imputed_file=path)
    # Learning curves (curve.csv, as train_agent writes it) for the hc oracle and Zero at 0.7 (3 seeds each) and
    # walker2d's IQL oracle (one seed): 4 evaluations each.
    for row in rows:
        if (row["cell"].startswith("hc-oracle-td3bc") or row["cell"].startswith("hc-zero-td3bc-d2-p0.7") or
                row["cell"].startswith("wk-oracle-iql")):
            row["agent_dir"] = w(f"agent-{row['cell']}")
            os.makedirs(row["agent_dir"], exist_ok=True)
            with open(os.path.join(row["agent_dir"], "curve.csv"), "w") as f:
                f.write("step,updates,eval_normalized_mean\n" +
                        "".join(f"{u},{u},{row['final_score'] * u / 1000}\n" for u in (250, 500, 750, 1000)))
    run = w("figures")
    write_run(run, rows)
    report(run, "--bin", args.bin)
    out = os.path.join(run, "report")
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    for name in FIGURES:  # each figure's section: its note says what it drew, not why it could not
        section = text.split(f"![{name}]({name})")[1].split("\n## ")[0]
        check("placeholder" not in section, f"{name}: {section.strip()}")
    # the 200k-row row holds the paper's numbers (same dataset name, rate, dims)
    col = dict(zip(table_row(text, 1, "| Dataset"), table_row(text, 1, "| halfcheetah-medium (200,000 rows) | 0.7")))
    check(col["Oracle"] == "41.00 ± 0.82 (n=3) [48.30]" and col["KNN"] == "31.00 ± 0.82 (n=3) [43.89]", col)
    figures = drawn(out)
    # Fig. 2: 2 dims: 3 methods x 2 rates; 3 dims: Zero and CORIMP at 0.7. One oracle line per panel. The paper:
    # Table 1's five rates of Zero and CORIMP (none for CORIMP-ctx), Table 3's md=3 row of both.
    expect_drawn(figures, "fig2_score_vs_rate.png", points=8, oracle_lines=2, paper_points=12)
    expect_drawn(figures, "fig5_dcor.png", matrices=3)
    # Fig. 6: TD3+BC vs rate at 2 dims: halfcheetah Zero and CORIMP at 0.3, 0.7 (4), walker2d both at 0.7 (2),
    # hopper Zero at 0.5 and 0.7 (2), Table 1's Zero at five rates for each of the three (15); TD3+BC vs dims at
    # rate 0.5: hopper Zero at 1 and 2 dims, Table 3's two hopper rows; IQL vs rate: walker2d CORIMP (1), no Zero
    # so no paper curve.
    expect_drawn(figures, "fig6_score_vs_rate_dims.png", points=11, paper_points=17, panels=3)
    # Fig. 7, panels (dataset, dims): hc/2 (Zero, CORIMP, CORIMP-ctx at two rates, KNN at one: 7 boxes of 3),
    # hc/3 (2 boxes of 3), walker 1M/2 (2 boxes of 2; IQL's CORIMP seed 0 is the same repair), hopper/2 at 0.7,
    # hopper/1 and hopper/2 at 0.5 (1 box of 3 each: hopper/2 is one panel of two rates), walker 200k/2 (3 of 2):
    # 6 panels.
    expect_drawn(figures, "fig7_rmse_box.png", boxes=17, dots=46, panels=6)
    # Fig. 8 at 2 dims / 0.7: TD3+BC oracle x 3 datasets, hc Zero, CORIMP, CORIMP-ctx, KNN, walker Zero,
    # CORIMP, hopper Zero (10 bars, all with error bars, 8 + 12 + 4 + 3 seed dots); IQL walker oracle and
    # CORIMP, one seed each (no error bars). Diamonds: Table 1 oracle x 3, hc Zero, CORIMP, KNN, walker
    # Zero, CORIMP, hopper Zero; Table 2 walker oracle and CORIMP.
    expect_drawn(figures, "fig8_bars.png", bars=12, error_bars=10, seed_dots=29, paper_markers=11)
    # Fig. 9: walker2d-medium (200k rows), seed 0: Zero, Mean, CORIMP, 60 rows each
    expect_drawn(figures, "fig9_pca.png", panels=3, points=180)
    # Fig. 10: TD3+BC halfcheetah (oracle and Zero, 3 seeds: two lines with bands) and IQL walker2d (the oracle's
    # one seed: a line, no band), 4 evaluations each; curves.csv holds every seed's: 7 curves of 4 rows.
    expect_drawn(figures, "fig10_learning_curves.png", panels=2, lines=3, bands=2, points=12)
    with open(os.path.join(out, "curves.csv")) as f:
        curves = list(csv.DictReader(f))
    check(len(curves) == 28 and curves[0]["updates"] == "250", f"curves.csv: {len(curves)} rows, {curves[:1]}")
    # A shard committed without its run folder: agent_dir names a path that is gone, the curves are in runs/
    moved = w("figures-moved")
    for row in rows:
        if row["agent_dir"]:
            name = os.path.basename(row["agent_dir"])
            os.makedirs(os.path.join(moved, "runs", name))
            shutil.copy(os.path.join(row["agent_dir"], "curve.csv"), os.path.join(moved, "runs", name))
    gone = lambda path: path and "/gone/" + os.path.basename(path)
    write_run(moved, [{**row, "agent_dir": gone(row["agent_dir"]), "dataset_file": gone(row["dataset_file"])}
                      for row in rows])
    report(moved, "--bin", args.bin)
    expect_drawn(drawn(os.path.join(moved, "report")), "fig10_learning_curves.png", panels=2, lines=3, bands=2,
                 points=12)
    check(drawn(os.path.join(moved, "report"))["fig5_dcor.png"]["matrices"] == 0, "Fig. 5 without its datasets")
    # ... and its datasets are gone too: Fig. 5 draws the matrices an earlier report kept beside it.
    for kept in glob.glob(os.path.join(out, "dcor_*.csv")):
        shutil.copy(kept, os.path.join(moved, "report"))
    report(moved, "--bin", args.bin)
    expect_drawn(drawn(os.path.join(moved, "report")), "fig5_dcor.png", matrices=3)
    return run


def check_aggregates(args, w):
    """Five seeds, by hand: IQM of [1, 2, 3, 4, 100] is mean(2, 3, 4) = 3; the oracle's [40 .. 48] has IQM 44;
    the intervals as numpy / scipy compute the percentile bootstrap; the same report twice is the same."""
    from scipy.stats import trim_mean
    zero, oracle = [1.0, 2.0, 3.0, 4.0, 100.0], [40.0, 42.0, 44.0, 46.0, 48.0]
    rows = [cell(f"o{s}", "hopper", "oracle", seed=s, score=v) for s, v in enumerate(oracle)]
    rows += [cell(f"z{s}", "hopper", "zero", seed=s, score=v, rmse=0.5) for s, v in enumerate(zero)]
    rows += [cell("c0", "hopper", "corimp", seed=0, score=30.0, rmse=0.2)]
    run = w("aggregates")
    write_run(run, rows)
    report(run, "--bin", args.bin)
    with open(os.path.join(run, "report", "report.json")) as f:
        first = json.load(f)["aggregates"]
    # no agent_dir and no runs/: Fig. 10 says the curves of its 11 scored trainings are gone
    check("each of its 11 trainings is gone" in drawn(run + "/report")["fig10_learning_curves.png"]["placeholder"],
          drawn(run + "/report")["fig10_learning_curves.png"])
    report(run, "--bin", args.bin)
    with open(os.path.join(run, "report", "report.json")) as f:
        check(json.load(f)["aggregates"] == first, "two reports of one run differ: the bootstrap is not seeded")
    by = {r["method"]: r for r in first}
    rng = np.random.default_rng(0)
    iqm_of = lambda v: trim_mean(np.asarray(v)[rng.integers(0, 5, (2000, 5))], 0.25, axis=1)
    z, o = iqm_of(zero), iqm_of(oracle)
    near = lambda a, b: np.allclose(a, b, rtol=0, atol=1e-9)
    check(by["zero"]["n"] == 5 and near(by["zero"]["mean"], 22.0) and near(by["zero"]["std"], np.std(zero)), by)
    check(near(by["zero"]["iqm"], 3.0) and near(by["oracle"]["iqm"], 44.0), by)
    check(near(by["zero"]["iqm_ci95"], np.percentile(z, [2.5, 97.5])), (by["zero"], np.percentile(z, [2.5, 97.5])))
    check(near(by["zero"]["percent_of_oracle"], 100 * 3 / 44), by["zero"])
    check(near(by["zero"]["percent_of_oracle_ci95"], np.percentile(100 * z / o, [2.5, 97.5])), by["zero"])
    check(by["corimp"]["n"] == 1 and by["corimp"]["iqm_ci95"] == [30.0, 30.0], by["corimp"])
    with open(os.path.join(run, "report", "report.md")) as f:
        text = f.read().split("## Aggregates over seeds")[1]
    line = next((l for l in text.splitlines() if "| CORIMP |" in l), "")
    check("1 (one seed)" in line and "30.00 [30.00, 30.00]" in line and "68.2%" in line, line)
    print(f"ok   aggregates: IQM 3 of {zero}, {by['zero']['percent_of_oracle']:.2f}% of oracle "
          f"[{by['zero']['percent_of_oracle_ci95'][0]:.2f}, {by['zero']['percent_of_oracle_ci95'][1]:.2f}]")


def check_shards(args, w):
    """Seeds 0-1 in one folder, seed 2 and a copy of seed 1 in another: merged; a copy whose score differs in
    the last bit (the CSVs' 8 digits agree, results.json's doubles do not) is named, and the exit code is 1."""
    make = lambda seed, score: [cell(f"hop-oracle-s{seed}", "hopper", "oracle", seed=seed, score=40.0 + seed),
                                cell(f"hop-zero-s{seed}", "hopper", "zero", seed=seed, score=score, rmse=0.5)]
    first, second, third = w("shard-a"), w("shard-b"), w("shard-c")
    write_run(first, make(0, 10.0) + make(1, 11.0))
    write_run(second, make(1, 11.0) + make(2, 12.0) + [cell("hop-mean-s2", "hopper", "mean", seed=2,
                                                          status="failed", error="x")])
    out = w("shards-report")
    report(first, second, "--out", out, "--bin", args.bin)
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    col = dict(zip(table_row(text, 1, "| Dataset"), table_row(text, 1, "| hopper-medium | 0.7")))
    check(col["Zero"] == "**11.00 ± 0.82 (n=3)** [9.45]" and col["Oracle"] == "41.00 ± 0.82 (n=3) [57.20]", col)
    check("Every cell held by two folders agrees." in text, text.split("## Shards")[1][:600])
    off = np.nextafter(11.0, 12.0)
    write_run(third, make(1, off), exact={"hop-zero-s1": {"final_score": off}})
    result = report(first, third, "--out", out, "--bin", args.bin, expect=1)
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    check(re.search(r"\| `hop-zero-s1` \| final_score \| 11\.0 \| 11\.000000000000002 \|", text),
          text.split("## Shards")[1][:800])
    check("hop-zero-s1" in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr)
    print("ok   shards: two folders merged (3 seeds); a cell differing in its last bit named:", result.stderr.strip())

def check_smoke(w):
    """Two cells, one done without an agent, one failed: every file still appears, each figure says why."""
    run = w("smoke")
    write_run(run, [cell("a", "hopper", "zero", agent="", rmse=0.4, dataset_file=w("gone.hdf5")),
                    cell("b", "hopper", "corimp", agent="", status="failed", error="corimp: no complete rows")])
    report(run, "--bin", w("no-bin"))
    out = os.path.join(run, "report")
    for name in FIGURES + ["report.md", "headline.md"]:
        check(os.path.getsize(os.path.join(out, name)) > 0, name)
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    check(text.count("placeholder image") >= 4 and "corimp: no complete rows" in text, text)
    check("gone.hdf5: no such file" in text.split("## Fig. 5")[1], text)
    print("ok   two-cell smoke run: report.md, headline.md and all six figures")


def check_errors(w):
    result = report(w("nowhere"), expect=1)
    lines = result.stderr.strip().splitlines()
    check(result.returncode == 1 and len(lines) == 1 and "results.csv: no such file" in lines[0], result)
    bad = w("bad")
    os.makedirs(bad)
    with open(os.path.join(bad, "results.csv"), "w") as f:
        f.write(",".join(c for c in COLUMNS if c != "rmse") + "\n")
    result = report(bad, expect=1)
    lines = result.stderr.strip().splitlines()
    check(result.returncode == 1 and len(lines) == 1 and "no column 'rmse'" in lines[0], result)
    write_run(bad, [cell("x", "hopper", "zero", rate="seven")])
    result = report(bad, expect=1)
    lines = result.stderr.strip().splitlines()
    check(result.returncode == 1 and len(lines) == 1 and "line 2: column 'rate'" in lines[0], result)
    print("ok   errors:", lines[0])


def check_paper_numbers():
    """The transcription agrees with the paper's own Average rows (where the paper is consistent)."""
    with open(os.path.join(os.path.dirname(SCRIPT), "paper_results.json")) as f:
        tables = json.load(f)["tables"]
    inconsistent = {("2", "halfcheetah-medium", "zero"), ("4", "walker2d-medium", "knn"),
                    ("4", "hopper-medium", "knn")}  # the paper's own, named in its notes
    count = 0
    for number, table in tables.items():
        for dataset, average in table["average"].items():
            rows = [r for r in table["rows"] if r["dataset"] == dataset]
            for method in ("zero", "mean", "mice", "knn", "corimp"):
                mean = np.mean([r[method][0] for r in rows])
                check((number, dataset, method) in inconsistent or abs(mean - average[method]) < 0.011,
                      (number, dataset, method, mean, average[method]))
                count += len(rows)
    print(f"ok   paper_results.json: {count} cells agree with the paper's Average rows")


def check_claims(w):
    """scripts/experiment_numbers.py's verdicts on a three-seed folder laid out as docs/results/converged (shards and
    report/), by hand: hopper's zero keeps 12 / 62 = 19% (supported: costs most), CORIMP 59 / 62 = 95% (near: supported;
    collapse: contradicted by it); walker2d has one seed, so every verdict there is unsettled; four imputers in the
    order of their RMSE give rho -1 with the exact p = 2 / 4! = 0.083, which settles nothing; the learning curves'
    windows give percent of the oracle along the training, and a window with no evaluation in it prints nothing."""
    folder = w("claims")
    scores = {"oracle": [60.0, 62.0, 64.0], "zero": [10.0, 12.0, 14.0], "knn": [30.0, 31.0, 32.0],
              "corimp": [58.0, 59.0, 60.0], "corimp_ctx": [61.0, 62.0, 63.0]}
    rmse = {"zero": 0.8, "knn": 0.6, "corimp": 0.5, "corimp_ctx": 0.1}
    shards = []
    for seed in range(3):
        rows = [cell(f"hop-{m}-s{seed}", "hopper", m, seed=seed, dims=(0, 1), score=v[seed], rmse=rmse.get(m))
                for m, v in scores.items()]
        for row in rows:  # learning curves: at 10k-20k updates every method is at half its final score
            row["agent_dir"] = f"/gone/runs/{row['cell']}"
            curve = os.path.join(folder, "shards", f"seed{seed}", "runs", row["cell"], "curve.csv")
            os.makedirs(os.path.dirname(curve))
            with open(curve, "w") as f:
                f.write("updates,eval_normalized_mean\n" + "".join(
                    f"{updates},{row['final_score'] * (0.5 if updates <= 20000 else 1.0)}\n"
                    for updates in (5000, 10000, 15000, 20000, 25000, 250000, 300000)))
        if seed == 0:
            rows += [cell(f"wk-{m}", "walker2d", m, dims=(0, 1), score=v[0] + 5, rmse=rmse.get(m))
                     for m, v in scores.items()]
        shards.append(os.path.join(folder, "shards", f"seed{seed}"))
        write_run(shards[-1], rows)
    report(*shards, "--out", os.path.join(folder, "report"))
    script = os.path.join(os.path.dirname(SCRIPT), "experiment_numbers.py")
    text = check_lib.run([PYTHON, script, folder], 0).stdout
    sections = dict(zip(["zero", "near", "collapse", "rmse"], text.split("claim: ")[1:]))
    check("td3bc hopper-medium: supported; zero 19% [" in sections["zero"], text)
    check("td3bc walker2d-medium: unsettled; zero" in sections["zero"] and "(fewer than 3 seeds)" in sections["zero"],
          sections["zero"])
    check("td3bc hopper-medium: supported; corimp 95% [" in sections["near"], sections["near"])
    check("td3bc hopper-medium: contradicted; zero 19%" in sections["collapse"], sections["collapse"])
    check("td3bc hopper-medium: unsettled; rho -1.00, exact p = 0.083 over 4 imputers (3+ seeds each); with 4 "
          "imputers p cannot go below 0.083" in sections["rmse"], sections["rmse"])
    check("td3bc all datasets: unsettled" in sections["rmse"] and "(1+ seeds per imputer)" in sections["rmse"],
          sections["rmse"])
    check("td3bc hopper-medium at 10k-20k updates (n=3): oracle 31.0, zero 6.0: 19% [" in text and
          "td3bc hopper-medium at 250k-300k updates (n=3): oracle 62.0, zero 12.0: 19% [" in text and
          "at 50k-100k" not in text and "walker2d-medium at" not in text, text)
    check(re.search(r"zero 19% \[\d+, \d+\], n=3, Welch \[-\d+\.\d, -\d+\.\d\] points", sections["zero"]),
          sections["zero"])
    # the Welch interval's ends are where scipy's Welch test of the shifted scores gives p = 0.05
    from scipy.stats import ttest_ind
    spec = importlib.util.spec_from_file_location("numbers", script)
    numbers_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(numbers_module)
    zero, oracle = np.array(scores["zero"]), np.array(scores["oracle"])
    for end in numbers_module.welch_interval(zero, oracle, 50.0):
        p = ttest_ind(zero - end, 0.5 * oracle, equal_var=False).pvalue
        check(abs(p - 0.05) < 1e-9, f"Welch interval end {end}: p = {p}")
    print("ok   experiment_numbers.py: the claims' verdicts on a three-seed folder, one-seed cells unsettled; "
          "the Welch interval's ends at scipy's p = 0.05")


def check_committed():
    """The committed reports, as a reader opens them: each report.json names all seven figures, each PNG exists
    and each figure drew a positive count; a placeholder is allowed only where its reason is files that are gone."""
    docs = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "results")
    reports = sorted(glob.glob(os.path.join(docs, "*", "report.md")) +
                     glob.glob(os.path.join(docs, "*", "report", "report.md")))
    found = [os.path.join(os.path.dirname(r), "report.json") for r in reports]
    check(len(found) >= 5, f"committed reports: {reports}")
    for path in found:  # what each figure drew is on record for every committed report
        check(os.path.isfile(path), f"{path}: no such file (redraw the report with scripts/experiment_report.py)")
    for path in found:
        folder = os.path.dirname(path)
        with open(path) as f:
            figures = json.load(f)["figures"]
        check(sorted(figures) == sorted(FIGURES), f"{path}: figures {sorted(figures)}")
        for name, counts in figures.items():
            check(os.path.isfile(os.path.join(folder, name)), f"{folder}/{name}: no such file")
            why = counts["placeholder"]
            if why is None:
                check(all(v > 0 for k, v in counts.items() if k in ("points", "bars", "dots", "matrices", "lines")
                          ) and any(v > 0 for k, v in counts.items() if k != "placeholder"), f"{path}: {name} {counts}")
            else:
                check(" gone" in why, f"{path}: {name} is a placeholder: {why}")
    print(f"ok   {len(found)} committed reports: every figure drew data or names the files that are gone")


def main():
    args = parse_arguments()
    check_committed()
    w = path_in(args.work)
    check_paper_numbers()
    check_figures(args, w)
    check_aggregates(args, w)
    check_claims(w)
    check_shards(args, w)
    check_full(args, w)
    check_smoke(w)
    check_errors(w)


if __name__ == "__main__":
    main()
