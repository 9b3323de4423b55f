#!/usr/bin/env python3
"""scripts/experiment_report.py on a small synthetic run: the tables' mean ± std over seeds, the best
imputer in bold, Rel. % against the oracle, the paper's numbers next to ours, the missing cells listed,
every figure written (Fig. 5 through the real dcor_matrix, Fig. 9 from tiny HDF5 files); a two-cell smoke
run still gives every file; a missing or malformed results.csv is one line on stderr and exit 1."""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess

import h5py
import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "experiment_report.py")
COLUMNS = ("cell,grid,env,quality,dataset,dim_count,dims,rate,pattern,method,agent,seed,steps,status,error,rmse,"
           "rmse_per_dim,missing_entries,impute_seconds,final_score,best_score,train_hours,dataset_file,"
           "corrupted_file,imputed_file,agent_dir,commit,version").split(",")
FIGURES = ["fig2_score_vs_rate.png", "fig5_dcor.png", "fig6_score_vs_rate_dims.png", "fig7_rmse_box.png",
           "fig8_bars.png", "fig9_pca.png"]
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
         rmse=None, quality="medium", dataset_file="", imputed_file=""):
    oracle = method == "oracle"
    return {"cell": name, "grid": "g", "env": env, "quality": quality, "dataset": "make_dataset",
            "dim_count": "" if oracle else len(dims), "dims": "" if oracle else ";".join(map(str, dims)),
            "rate": "" if oracle else rate, "pattern": "block", "method": method, "agent": agent, "seed": seed,
            "steps": 1000 if agent else "", "status": status, "error": error,
            "rmse": "" if rmse is None else rmse, "rmse_per_dim": "" if rmse is None else f"{rmse};{rmse}",
            "missing_entries": 10, "impute_seconds": 0.5, "final_score": "" if score is None else score,
            "best_score": "" if score is None else score + 1, "train_hours": 0.1 if agent else "",
            "dataset_file": dataset_file, "corrupted_file": "", "imputed_file": imputed_file, "agent_dir": "",
            "commit": "abc123", "version": "0.1"}


def write_run(run, rows):
    os.makedirs(run, exist_ok=True)
    with open(os.path.join(run, "results.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    with open(os.path.join(run, "results.json"), "w") as f:
        json.dump({"experiment": "synthetic", "commit": "abc123", "versions": {}, "wall_seconds": 7200,
                   "cells": []}, f)


def report(run, *extra, expect_ok=True):
    result = subprocess.run(["/usr/bin/python3", SCRIPT, run, *extra], capture_output=True, text=True)
    if expect_ok:
        assert result.returncode == 0, f"exit {result.returncode}\n{result.stdout}\n{result.stderr}"
    return result


def table_row(text, table, start):
    """The line of `table`'s markdown that starts with `start`."""
    section = text.split(f"### Table {table}:")[1].split("###")[0]
    line = next((l for l in section.splitlines() if l.startswith(start)), None)
    assert line, f"Table {table}: no row '{start}' in\n{section}"
    return [c.strip() for c in line.strip("|").split("|")]


def pm(values):
    return f"{np.mean(values):.2f} ± {np.std(values):.2f}"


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
    assert col["Oracle"] == f"{pm(scores['oracle'])} (48.30)", col
    assert col["Zero"] == f"{pm(scores['zero'])} (6.78)", col
    assert col["KNN"] == f"{pm(scores['knn'])} (43.89)", col
    assert col["CORIMP"] == f"{pm(scores['corimp'])} (45.02)", col
    assert col["CORIMP-ctx"] == f"**{pm(scores['corimp_ctx'])}**", col  # best of the imputers; no paper number
    assert "LR" not in col and "Mean" not in col, f"methods without a scored cell get no column: {head}"
    oracle = np.mean(scores["oracle"])
    assert col["Rel. % CORIMP"] == f"{100 * np.mean(scores['corimp']) / oracle:.2f}% (93.21%)", col
    assert col["Rel. % CORIMP-ctx"] == f"{100 * np.mean(scores['corimp_ctx']) / oracle:.2f}%", col
    print("ok   Table 1 row:", " | ".join(row))
    # Table 2 (IQL) holds its own oracle; Table 3 (rate 0.5) the 3-dim row with Table 3's paper number.
    col2 = dict(zip(table_row(text, 2, "| Dataset"), table_row(text, 2, "| halfcheetah-medium | 0.7")))
    # one seed: the mean alone (no spread to show)
    assert col2["Oracle"] == "47.00 (48.30)" and col2["CORIMP"] == "**44.00** (45.17)", col2
    assert col2["Rel. % CORIMP"] == f"{100 * 44 / 47:.2f}% (93.52%)", col2
    col3 = dict(zip(table_row(text, 3, "| Dataset"), table_row(text, 3, "| halfcheetah-medium | 3")))
    assert col3["Zero"] == "**12.00 ± 2.00** (17.02)" and col3["Oracle"] == f"{pm(scores['oracle'])} (48.30)", col3
    assert "No scored cells of this table" in text.split("### Table 4:")[1].split("###")[0]
    bag = dict(zip(table_row(text, 1, "| Dataset"), table_row(text, 1, "| walker2d-medium (rosbag) | 0.7")))
    assert bag["CORIMP"] == "**20.00**" and bag["Oracle"] == "–", bag
    burst = text.split("### Table 1 (burst masking):")[1].split("###")[0]
    assert "| halfcheetah-medium | 0.7 | 48.00 ± 1.63 | **30.00** | 62.50% |" in burst, burst
    print("ok   Tables 2-3: IQL oracle and rate-0.5 dims rows with the paper's numbers; Table 4 says it is empty")

    # Missing cells: listed with their error, and named under the tables they belong to.
    missing = text.split("## Missing cells")[1]
    assert re.search(r"\| `hc-mice-s0` \| failed \|.*\| mice: singular matrix \|", missing), missing
    assert "| `hc-mean-s0` | pending |" in missing, missing
    assert "`hc-mice-s0` (failed)" in text.split("### Table 1:")[1].split("###")[0]
    print("ok   missing cells listed with their errors")

    with open(os.path.join(out, "headline.md")) as f:
        headline = f.read()
    line = next(l for l in headline.splitlines() if l.startswith("| halfcheetah-medium"))
    assert f"{pm(scores['corimp'])} (45.02)" in line and "– (40.93)" in line, line  # LR: paper only
    print("ok   headline:", line)

    for name in FIGURES:
        with open(os.path.join(out, name), "rb") as f:
            assert f.read(8) == PNG, name
        assert f"![{name}]({name})" in text, name
    dcor = np.loadtxt(os.path.join(out, "dcor_hopper-medium.hdf5.csv"), delimiter=",")
    assert dcor.shape == (3, 3) and np.allclose(np.diag(dcor), 1.0), dcor
    fig5 = text.split("## Fig. 5")[1].split("## ")[0]
    assert "skipped" not in fig5, f"all three medium files exist: {fig5}"
    fig9 = text.split("## Fig. 9")[1].split("## ")[0]
    assert "placeholder" not in fig9 and "rows 0–99 of seed 0" in fig9, fig9
    print("ok   every figure written; dcor_matrix ran on the three medium files; Fig. 9 from the imputed files")
    return result


def check_smoke(w):
    """Two cells, one done without an agent, one failed: every file still appears, each figure says why."""
    run = w("smoke")
    write_run(run, [cell("a", "hopper", "zero", agent="", rmse=0.4, dataset_file=w("gone.hdf5")),
                    cell("b", "hopper", "corimp", agent="", status="failed", error="corimp: no complete rows")])
    report(run, "--bin", w("no-bin"))
    out = os.path.join(run, "report")
    for name in FIGURES + ["report.md", "headline.md"]:
        assert os.path.getsize(os.path.join(out, name)) > 0, name
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    assert text.count("placeholder image") >= 4 and "corimp: no complete rows" in text, text
    assert "gone.hdf5: no such file" in text.split("## Fig. 5")[1], text
    print("ok   two-cell smoke run: report.md, headline.md and all six figures")


def check_errors(w):
    result = report(w("nowhere"), expect_ok=False)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1 and "results.csv: no such file" in lines[0], result
    bad = w("bad")
    os.makedirs(bad)
    with open(os.path.join(bad, "results.csv"), "w") as f:
        f.write(",".join(c for c in COLUMNS if c != "rmse") + "\n")
    result = report(bad, expect_ok=False)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1 and "no column 'rmse'" in lines[0], result
    write_run(bad, [cell("x", "hopper", "zero", rate="seven")])
    result = report(bad, expect_ok=False)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 1 and len(lines) == 1 and "line 2: column 'rate'" in lines[0], result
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
                assert (number, dataset, method) in inconsistent or abs(mean - average[method]) < 0.011, \
                    (number, dataset, method, mean, average[method])
                count += len(rows)
    print(f"ok   paper_results.json: {count} cells agree with the paper's Average rows")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    w = lambda name: os.path.join(args.work, name)
    check_paper_numbers()
    check_full(args, w)
    check_smoke(w)
    check_errors(w)


if __name__ == "__main__":
    main()
