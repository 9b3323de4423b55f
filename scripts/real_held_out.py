#!/usr/bin/env python3
"""The live models on bags they never saw: for each Franka Panda bag of ../shared/data/real, corimp_seq is fitted
on the four others (as scripts/make_real_model.sh does for the live replay: converted together, channels dropped
with the replay's spec, --time-view past for a causal node, next_step for a delayed one; its MLP and its ridge map,
--sequence-model) and repairs the held-out bag, corrupted with the same spec and seed, next to hold-last and zero-fill on the same entries. A live node
repairs row for row what this offline run does (test_live_repair and real_replay.test check that), so this is the
live comparison over every bag and several seeds rather than one replay. Writes OUT/held_out.csv (one row per
held-out bag, setting, seed, method and dim) and OUT/held_out.md (ratios to hold-last with bootstrap intervals).

  /usr/bin/python3 scripts/real_held_out.py --bin build/bin --work /tmp/held_out --out docs/results/real
Nothing made from the bags is written to OUT but the numbers."""
import argparse
import csv
import json
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
BAGS = ["pih_1", "pih_2", "pih_3", "pih_back_2", "pih_back_3"]
SETTINGS = [  # (pattern, rate, dims): the live replay's three, then the same patterns at 4 dims
    ("block", 0.3, "1,3"), ("burst", 0.3, "1,3"), ("block", 0.5, "0,1"),
    ("block", 0.3, "0,1,2,3"), ("burst", 0.3, "0,1,2,3"), ("block", 0.5, "0,1,2,3"),
]
VIEWS = {"causal": "past", "delayed": "next_step"}
MODELS = ["mlp", "ridge"]
LEARNED = [f"corimp_seq_{model}_{mode}" for model in MODELS for mode in VIEWS]
BASELINES = ["zero", "hold_last"]
SEEDS = list(range(12))


def run(*args):
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"real_held_out: {' '.join(map(str, args))} failed: {done.stderr.strip().splitlines()[-1:]}")
    return done.stdout


def per_dim(json_path, dims):
    """{method: [(dim, entries, rmse)]} from impute_dataset's --json."""
    out = {}
    for r in json.loads(pathlib.Path(json_path).read_text())["results"]:
        out[r["method"]] = [(d, r["rmse_missing_per_dim"][d], r["rmse_per_dim"][d]) for d in dims]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default=str(ROOT / "build" / "bin"))
    parser.add_argument("--work", required=True, help="folder for the converted, corrupted and repaired files")
    parser.add_argument("--out", default=str(ROOT / "docs" / "results" / "real"))
    parser.add_argument("--seeds", default=",".join(map(str, SEEDS)))
    parser.add_argument("--bags", default=",".join(BAGS))
    args = parser.parse_args()
    bindir, work, out = pathlib.Path(args.bin), pathlib.Path(args.work), pathlib.Path(args.out)
    work.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    real = ROOT.parent / "shared" / "data" / "real"
    config = ROOT / "config" / "converter_franka.yaml"
    table = []
    for held in args.bags.split(","):
        others = [real / f"franka_panda_gpmpc_{b}.bag" for b in BAGS if b != held]
        base = work / held
        base.mkdir(exist_ok=True)
        run(bindir / "bag_to_hdf5", *others, "-o", base / "train.hdf5", "--config", config, "--quiet")
        run(bindir / "bag_to_hdf5", real / f"franka_panda_gpmpc_{held}.bag", "-o", base / "replay.hdf5", "--config",
            config, "--quiet")
        for pattern, rate, dims in SETTINGS:
            dim_list = [int(d) for d in dims.split(",")]
            for seed in map(int, args.seeds.split(",")):
                tag = f"{pattern}-r{rate}-d{dims.replace(',', '')}-s{seed}"
                missing = ["--pattern", pattern, "--dim-list", dims, "--rate", rate, "--mean-burst", 10, "--seed", seed]
                run(bindir / "corrupt_dataset", base / "train.hdf5", base / f"train-{tag}.hdf5", *missing)
                run(bindir / "corrupt_dataset", base / "replay.hdf5", base / f"replay-{tag}.hdf5", *missing)
                results = {}
                run(bindir / "impute_dataset", base / f"replay-{tag}.hdf5", base / f"base-{tag}.hdf5", "--method",
                    ",".join(BASELINES), "--truth", base / "replay.hdf5", "--json", base / f"base-{tag}.json",
                    "--quiet")
                results.update(per_dim(base / f"base-{tag}.json", dim_list))
                for kind in MODELS:
                    for mode, view in VIEWS.items():
                        name = f"{tag}-{kind}-{view}"
                        run(bindir / "impute_dataset", base / f"train-{tag}.hdf5", base / f"fit-{name}.hdf5",
                            "--method", "corimp_seq", "--context", "state", "--time-view", view, "--sequence-model",
                            kind, "--seed", seed, "--model-out", base / f"model-{name}.h5", "--quiet")
                        run(bindir / "impute_dataset", base / f"replay-{tag}.hdf5", base / f"repaired-{name}.hdf5",
                            "--model", base / f"model-{name}.h5", "--context", "state", "--truth",
                            base / "replay.hdf5", "--json", base / f"{name}.json", "--quiet")
                        results[f"corimp_seq_{kind}_{mode}"] = per_dim(base / f"{name}.json", dim_list)["corimp_seq"]
                for method, dims_scored in results.items():
                    for dim, entries, rmse in dims_scored:
                        table.append({"bag": held, "pattern": pattern, "rate": rate, "dims": dims, "seed": seed,
                                      "method": method, "dim": dim, "entries": entries, "rmse_nm": rmse})
                print(f"real_held_out: {held} {tag} done", file=sys.stderr)
    with open(out / "held_out.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    write_markdown(table, out / "held_out.md")


def pooled(rows):
    """RMSE over all the rows' entries."""
    n = sum(r["entries"] for r in rows)
    return float(np.sqrt(sum(r["rmse_nm"] ** 2 * r["entries"] for r in rows) / n)) if n else float("nan")


def ratio_interval(table, method, setting, draws=2000):
    """method's pooled RMSE over hold-last's, a 95% bootstrap interval over (bag, seed) units, and in how many
    units the method is worse than hold-last."""
    units = sorted({(r["bag"], r["seed"]) for r in table if (r["pattern"], r["rate"], r["dims"]) == setting})
    by_unit = {u: ([r for r in table if (r["bag"], r["seed"]) == u and (r["pattern"], r["rate"], r["dims"]) == setting
                    and r["method"] == method],
                   [r for r in table if (r["bag"], r["seed"]) == u and (r["pattern"], r["rate"], r["dims"]) == setting
                    and r["method"] == "hold_last"]) for u in units}
    point = pooled(sum((a for a, _ in by_unit.values()), [])) / pooled(sum((b for _, b in by_unit.values()), []))
    rng = np.random.default_rng(0)
    ratios = []
    for _ in range(draws):
        pick = [units[i] for i in rng.integers(0, len(units), len(units))]
        ratios.append(pooled(sum((by_unit[u][0] for u in pick), [])) / pooled(sum((by_unit[u][1] for u in pick), [])))
    low, high = np.percentile(ratios, [2.5, 97.5])
    worse = sum(pooled(a) > pooled(b) for a, b in by_unit.values())
    return point, low, high, worse, len(units)


def write_markdown(table, path):
    methods = BASELINES + LEARNED
    seeds = sorted({r["seed"] for r in table})
    lines = ["# The live models on bags they never saw (`scripts/real_held_out.py`)", "",
             "For each Franka bag, corimp_seq fitted on the four others (`--time-view past` for a causal node, "
             "`next_step` for a delayed one) repairs the held-out bag with the same missing spec and seed. RMSE in Nm "
             f"over the dropped entries, pooled over the bags' entries, seeds {seeds}; the ratio to hold-last with a "
             "95% bootstrap interval over the (bag, seed) pairs. Bold: the best of the row. Columns "
             "`corimp_seq_MAP_MODE`: its map (`--sequence-model mlp` or `ridge`) for a node's context mode.", "",
             "| setting | joint | " + " | ".join(methods) + " |", "|---" * (len(methods) + 2) + "|"]
    for setting in SETTINGS:
        rows = [r for r in table if (r["pattern"], r["rate"], r["dims"]) == setting]
        if not rows:
            continue
        name = f"{setting[0]} {setting[1]}" + (" (10)" if setting[0] == "burst" else "") + f", dims {setting[2]}"
        for dim in sorted({r["dim"] for r in rows}) + ["all"]:
            values = [pooled([r for r in rows if r["method"] == m and (dim == "all" or r["dim"] == dim)])
                      for m in methods]
            cells = [f"{v:.3f}" for v in values]
            best = int(np.nanargmin(values))
            cells[best] = f"**{cells[best]}**"
            joint = "all dropped" if dim == "all" else f"panda_joint{dim + 1}"
            lines.append(f"| {name} | {joint} | " + " | ".join(cells) + " |")
    lines += ["", "Against hold-last: the ratio of the pooled RMSEs, its 95% interval, and in how many (bag, seed) pairs the "
              "repair is worse than holding.", "",
              "| setting | " + " | ".join(f"{m} / hold_last" for m in methods[2:]) + " | bags × seeds |",
              "|---" * (len(methods)) + "|"]
    for setting in SETTINGS:
        if not any((r["pattern"], r["rate"], r["dims"]) == setting for r in table):
            continue
        cells, units = [], 0
        for m in methods[2:]:
            point, low, high, worse, units = ratio_interval(table, m, setting)
            cells.append(f"{point:.2f} [{low:.2f}, {high:.2f}], {worse} worse")
        lines.append(f"| {setting[0]} {setting[1]}, dims {setting[2]} | " + " | ".join(cells) + f" | {units} |")
    bags = sorted({r["bag"] for r in table}, key=BAGS.index)
    lines += ["", "Per held-out bag: each learned repair's pooled RMSE over hold-last's, over the seeds.", "",
              "| setting | method | " + " | ".join(bags) + " |", "|---" * (len(bags) + 2) + "|"]
    for setting in SETTINGS:
        rows = [r for r in table if (r["pattern"], r["rate"], r["dims"]) == setting]
        for m in methods[2:] if rows else []:
            ratio = lambda bag: (pooled([r for r in rows if r["bag"] == bag and r["method"] == m]) /
                                 pooled([r for r in rows if r["bag"] == bag and r["method"] == "hold_last"]))
            lines.append(f"| {setting[0]} {setting[1]}, dims {setting[2]} | {m} | " +
                         " | ".join(f"{ratio(bag):.2f}" for bag in bags) + " |")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
