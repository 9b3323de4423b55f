#!/usr/bin/env python3
"""The offline repair tables of docs/results/real, one per robot (--robot):
- franka: the five Franka Panda bags of ../shared/data/real converted together (config/converter_franka.yaml: one
  episode per bag, torques in Nm) -> OUT/offline.{csv,md};
- ur6dof: the 6-DoF arm's bag (config/converter_ur6dof.yaml: nameless JointStates read by index, no velocities,
  efforts in undocumented units) -> OUT/offline_ur6dof.{csv,md}.
Channels are dropped with corrupt_dataset (block at rates 0.3 and 0.5, burst at 0.3 with mean burst 10 rows; 2 and
4 dims; seeds 0-2), repaired by every method of impute_dataset (--context state), and scored per bag from the
written files with h5py: RMSE over the dropped entries in the data's units and as a share of each channel's std in
that bag. OUT/<stem>.csv has one row per bag, setting, seed and method; OUT/<stem>.md the mean ± std over the seeds.

  /usr/bin/python3 scripts/real_results.py --bin build/bin --work /tmp/real --out docs/results/real [--robot ur6dof]
Nothing made from the bags is written to OUT but the numbers."""
import argparse
import csv
import json
import pathlib
import subprocess
import sys

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
# robot: (bag file prefix, bags, converter config, output stem, what the table is of, unit)
ROBOTS = {
    "franka": ("franka_panda_gpmpc_", ["pih_1", "pih_2", "pih_3", "pih_back_2", "pih_back_3"],
               "converter_franka.yaml", "offline", "the Franka Panda's torques", "Nm"),
    "ur6dof": ("", ["ur6dof_gpmpc_acc_twobag_r1"], "converter_ur6dof.yaml", "offline_ur6dof",
               "the 6-DoF arm's efforts",
               "the bag's effort units (undocumented; they look like motor currents)"),
}
FITTED = ["zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "corimp_seq"]
# corimp_seq with its ridge map (--sequence-model ridge), fitted in a call of its own
METHODS = FITTED + ["corimp_seq_ridge"]
SETTINGS = [  # (pattern, rate, dims)
    ("block", 0.3, "0,1"), ("block", 0.5, "0,1"), ("burst", 0.3, "0,1"),
    ("block", 0.3, "0,1,2,3"), ("block", 0.5, "0,1,2,3"), ("burst", 0.3, "0,1,2,3"),
]
SEEDS = [0, 1, 2]


def run(*args):
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"real_results: {' '.join(map(str, args))} failed: {done.stderr.strip().splitlines()[-1:]}")
    return done.stdout


def score(truth, gappy_mask, repaired, bounds, bags):
    """Per bag: RMSE over dropped entries whose truth is known, in its units and as a share of each channel's std."""
    rows = []
    for bag, (b, e) in zip(bags, bounds):
        known = truth["mask"][b:e] == 1
        dropped = (gappy_mask[b:e] == 0) & known
        error = repaired[b:e] - truth["actions"][b:e]
        std = np.array([truth["actions"][b:e][known[:, j], j].std() for j in range(error.shape[1])])
        if dropped.sum() == 0:
            continue
        rows.append({"bag": bag, "entries": int(dropped.sum()),
                     "rmse_nm": float(np.sqrt(np.mean(error[dropped] ** 2))),
                     "rmse_share": float(np.sqrt(np.mean((error / std)[dropped] ** 2)))})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default=str(ROOT / "build" / "bin"))
    parser.add_argument("--work", required=True, help="folder for the converted and repaired files")
    parser.add_argument("--out", default=str(ROOT / "docs" / "results" / "real"))
    parser.add_argument("--seeds", default=",".join(map(str, SEEDS)))
    parser.add_argument("--robot", choices=sorted(ROBOTS), default="franka")
    args = parser.parse_args()
    prefix, labels, config_name, stem, title, unit = ROBOTS[args.robot]
    bindir, work, out = pathlib.Path(args.bin), pathlib.Path(args.work), pathlib.Path(args.out)
    work.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    bags = [ROOT.parent / "shared" / "data" / "real" / f"{prefix}{label}.bag" for label in labels]
    config = ROOT / "config" / config_name
    data = work / f"{args.robot}.hdf5"
    run(bindir / "bag_to_hdf5", *bags, "-o", data, "--config", config, "--quiet")
    # Each bag is a recording of its own, so its rows are the ones it gives alone (pih_3 also has a gap of its own,
    # an episode end inside the bag).
    bounds, start = [], 0
    for bag in bags:
        run(bindir / "bag_to_hdf5", bag, "-o", work / "one.hdf5", "--config", config, "--quiet")
        with h5py.File(work / "one.hdf5", "r") as f:
            bounds.append((start, start + f["actions"].shape[0]))
        start = bounds[-1][1]
    with h5py.File(data, "r") as f:
        truth = {"actions": f["actions"][:], "mask": f["action_mask"][:] if "action_mask" in f else None}
        episodes = int(f["terminals"][:].sum() + f["timeouts"][:].sum())
    if truth["mask"] is None:
        truth["mask"] = np.ones_like(truth["actions"], dtype=np.uint8)
    if start != truth["actions"].shape[0]:
        sys.exit(f"real_results: the bags alone give {start} rows, together {truth['actions'].shape[0]}")
    table = []
    for pattern, rate, dims in SETTINGS:
        for seed in map(int, args.seeds.split(",")):
            tag = f"{args.robot}-{pattern}-r{rate}-d{dims.replace(',', '')}-s{seed}"
            gappy = work / f"{tag}.hdf5"
            run(bindir / "corrupt_dataset", data, gappy, "--dim-list", dims, "--rate", rate, "--pattern", pattern,
                "--mean-burst", 10, "--seed", seed)
            run(bindir / "impute_dataset", gappy, work / f"{tag}-repaired.hdf5", "--method", ",".join(FITTED),
                "--context", "state", "--truth", data, "--seed", seed, "--json", work / f"{tag}.json", "--quiet")
            run(bindir / "impute_dataset", gappy, work / f"{tag}-repaired-corimp_seq_ridge.hdf5", "--method",
                "corimp_seq", "--sequence-model", "ridge", "--context", "state", "--truth", data, "--seed", seed,
                "--json", work / f"{tag}-ridge.json", "--quiet")
            fits = {r["method"]: r for r in json.loads((work / f"{tag}.json").read_text())["results"]}
            fits["corimp_seq_ridge"] = json.loads((work / f"{tag}-ridge.json").read_text())["results"][0]
            with h5py.File(gappy, "r") as f:
                mask = f["action_mask"][:]
            for method in METHODS:
                with h5py.File(work / f"{tag}-repaired-{method}.hdf5", "r") as f:
                    repaired = f["actions"][:]
                for row in score(truth, mask, repaired, bounds, labels):
                    table.append({"pattern": pattern, "rate": rate, "dims": dims, "seed": seed, "method": method,
                                  "fallback_rows": fits[method].get("fallback_rows", 0), **row})
            print(f"real_results: {tag} done", file=sys.stderr)
    with open(out / f"{stem}.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    layout = (f"The {len(bags)} bags converted together" if len(bags) > 1 else "The bag converted") + \
        f" (`config/{config_name}`: {truth['actions'].shape[0]:,} rows, {episodes} episode" + \
        ("s)" if episodes > 1 else ")")
    write_markdown(table, out / f"{stem}.md", labels, title, unit, layout)


def write_markdown(table, path, bags, title, unit, layout):
    lines = [f"# Offline repair of {title} (`scripts/real_results.py`)", "",
             f"RMSE over the dropped entries, in {unit}, mean ± std over seeds "
             f"{sorted({r['seed'] for r in table})} (the seed draws the mask and the fits); in brackets the RMSE "
             f"as a share of each channel's std in that bag. {layout}, every method fitted on the corrupted file "
             "itself (`impute_dataset --method ... --context state`; `corimp_seq_ridge`: corimp_seq with "
             "`--sequence-model ridge`). Bold: the best mean of the row.", ""]
    for pattern, rate, dims in SETTINGS:
        rows = [r for r in table if (r["pattern"], r["rate"], r["dims"]) == (pattern, rate, dims)]
        if not rows:
            continue
        lines += [f"## {pattern}, rate {rate}, dims {dims}" + (" (mean burst 10 rows)" if pattern == "burst" else ""),
                  "", "| bag | " + " | ".join(METHODS) + " |", "|---" * (len(METHODS) + 1) + "|"]
        for bag in bags + (["all"] if len(bags) > 1 else []):
            cells, means = [], []
            for method in METHODS:
                picked = [r for r in rows if r["method"] == method and (bag == "all" or r["bag"] == bag)]
                if bag == "all":  # pooled over bags per seed, weighted by entries
                    per_seed = {}
                    for r in picked:
                        s = per_seed.setdefault(r["seed"], [0.0, 0.0, 0])
                        s[0] += r["rmse_nm"] ** 2 * r["entries"]
                        s[1] += r["rmse_share"] ** 2 * r["entries"]
                        s[2] += r["entries"]
                    nm = [np.sqrt(a / n) for a, _, n in per_seed.values()]
                    share = [np.sqrt(b / n) for _, b, n in per_seed.values()]
                else:
                    nm = [r["rmse_nm"] for r in picked]
                    share = [r["rmse_share"] for r in picked]
                means.append(np.mean(nm))
                cells.append(f"{np.mean(nm):.3f} ± {np.std(nm):.3f} ({np.mean(share):.2f})")
            best = int(np.argmin(means))
            cells[best] = f"**{cells[best]}**"
            lines.append(f"| {bag} | " + " | ".join(cells) + " |")
        lines.append("")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
