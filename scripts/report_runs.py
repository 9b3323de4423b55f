"""Reading experiment run folders for the report: one results.csv row per cell, several folders (shards of
one grid: a seed each, or runs from several machines) merged by cell id. A cell two folders both finished
must have the same settings and results bit for bit (compared in results.json, which holds the exact
doubles; results.csv rounds to 8 digits); the merge names every cell that differs."""
import csv
import json
import os
from collections import namedtuple

COLUMNS = ("cell,grid,env,quality,dataset,dim_count,dims,rate,pattern,method,agent,seed,steps,status,error,rmse,"
           "rmse_per_dim,missing_entries,impute_seconds,final_score,best_score,train_hours,dataset_file,"
           "corrupted_file,imputed_file,agent_dir,commit,version").split(",")
NUMBERS = {"dim_count": int, "seed": int, "steps": int, "missing_entries": int, "rate": float, "rmse": float,
           "impute_seconds": float, "final_score": float, "best_score": float, "train_hours": float}
D4RL_ROWS = 1000000  # rows per policy of D4RL's datasets (medium-expert: two such halves)
# What makes a cell what it is, and what it found: two folders' copies of a finished cell must agree on these.
# Times, paths, commit and version may differ between machines.
COMPARED = ("env", "quality", "dataset", "dataset_size", "dims", "rate", "pattern", "method", "agent", "seed", "steps",
            "rmse", "rmse_per_dim", "missing_entries", "final_score", "best_score")

Difference = namedtuple("Difference", "cell column first second first_run second_run")
Runs = namedtuple("Runs", "cells meta folders differences")


class ReadError(Exception):
    pass


def dataset_names(row):
    """(name, label): the one place that says what a cell's dataset is called.

    name is the D4RL dataset the data stands for ("halfcheetah-medium"): what a figure about that dataset
    selects by and what the paper's numbers are looked up under, whatever make_dataset's size. Data recorded
    through rosbag and a user's file are datasets of their own: no name. label is what a table row or a
    legend shows and what seeds are grouped by: the name plus the size when it is not D4RL's, since two
    sizes are two datasets."""
    base = f"{row['env']}-{row['quality']}"
    size = (row.get("dataset_size") or "").strip()
    if row["dataset"] == "rosbag":
        return None, base + " (rosbag)"
    if row["dataset"] == "file":
        return None, f"{base} ({os.path.basename(row['dataset_file'])})"
    if size and int(float(size)) not in (0, D4RL_ROWS):
        per = " per policy" if row["quality"] == "medium-expert" else ""  # make_dataset writes 2 x size there
        return base, f"{base} ({int(float(size)):,} rows{per})"
    return base, base


def parse_row(row, line, path):
    cell = dict(row)
    for name, kind in NUMBERS.items():
        text = row[name].strip()
        try:
            cell[name] = kind(float(text)) if text else None
        except ValueError:
            raise ReadError(f"{path} line {line}: column '{name}': '{text}' is not a number")
    if cell["rate"] is not None:
        cell["rate"] = round(cell["rate"], 6)  # "0.7" and "0.70000001" are the same grid point
    cell["dims"] = [int(d) for d in row["dims"].split(";") if d.strip()]
    cell["rmse_per_dim"] = [float(v) for v in row["rmse_per_dim"].split(";") if v.strip()]
    cell["name"], cell["label"] = dataset_names(row)
    cell["scored"] = row["status"] == "done" and bool(row["agent"]) and cell["final_score"] is not None
    return cell


def read_table(run):
    path = os.path.join(run, "results.csv")
    if not os.path.isfile(path):
        raise ReadError(f"{path}: no such file")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if not reader.fieldnames:
            raise ReadError(f"{path}: empty, expected a header line")
        for name in COLUMNS:
            if name not in reader.fieldnames:
                raise ReadError(f"{path}: no column '{name}'")
        rows = list(reader)
    cells = [parse_row(row, line, path) for line, row in enumerate(rows, start=2)]
    for cell in cells:  # a shard committed without its cache keeps each training's curve in RUN/runs/<name>
        here = os.path.join(run, "runs", os.path.basename(cell["agent_dir"].rstrip("/")))
        if cell["agent_dir"] and not os.path.isdir(cell["agent_dir"]) and os.path.isdir(here):
            cell["agent_dir"] = here
    return rows, cells


def read_meta(run):
    path = os.path.join(run, "results.json")
    if not os.path.isfile(path):
        return {}
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as error:
        raise ReadError(f"{path}: not JSON ({error})")


def compared_values(row, exact_cells):
    """(CSV text, exact) of a cell's COMPARED columns; exact from results.json (None when the folder has none)."""
    exact = exact_cells.get(row["cell"])
    return ({k: row.get(k, "") for k in COMPARED}, None if exact is None else {k: exact.get(k) for k in COMPARED})


def differing(first, second):
    """The COMPARED columns two copies of a cell disagree on: exactly where both folders hold results.json."""
    use = 1 if first[1] is not None and second[1] is not None else 0
    return [(k, first[use][k], second[use][k]) for k in COMPARED if first[use][k] != second[use][k]]


def merge_meta(metas):
    names = sorted({m.get("experiment") for m in metas if m.get("experiment")})
    commits = sorted({m.get("commit") for m in metas if m.get("commit")})
    merged = {"experiment": " + ".join(names), "commit": ", ".join(commits)}
    walls = [m["wall_seconds"] for m in metas if m.get("wall_seconds")]
    if walls:
        merged["wall_seconds"] = sum(walls)
    return merged


def load_runs(folders):
    """Every folder's cells, merged by id in first-seen order. A done copy replaces a failed / pending one;
    two done copies that differ in a COMPARED value are Differences (the first folder's copy is kept)."""
    kept, metas, differences = {}, [], []
    for folder in folders:
        meta = read_meta(folder)
        metas.append(meta)
        rows, cells = read_table(folder)
        exact_cells = {c["cell"]: c for c in meta.get("cells", []) if "cell" in c}
        for row, cell in zip(rows, cells):
            values = compared_values(row, exact_cells)
            if cell["cell"] not in kept:
                kept[cell["cell"]] = (cell, values, folder)
                continue
            first, first_values, first_folder = kept[cell["cell"]]
            if first["status"] != "done":
                if cell["status"] == "done":
                    kept[cell["cell"]] = (cell, values, folder)
                continue
            if cell["status"] != "done":
                continue
            differences += [Difference(cell["cell"], column, a, b, first_folder, folder)
                            for column, a, b in differing(first_values, values)]
    return Runs([c for c, _, _ in kept.values()], merge_meta(metas), list(folders), differences)
