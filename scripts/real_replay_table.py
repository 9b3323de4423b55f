#!/usr/bin/env python3
"""real_replay_table.py: scripts/real_replay.sh's table from repair_monitor's JSON files (one per context mode).

Per dropped channel and mode: the repaired, hold-last and zero-fill RMSE (over the entries after the channel's
first observed value: before it hold-last holds nothing) in Nm and as a share of the channel's
std over the replay (the monitor's truth_std), the imputed entries, and the same model's RMSE offline
(impute_dataset --json on the same bag and missing spec). Writes the table as JSON to --out.
Arguments after the flags: MODE=MONITOR_JSON=OFFLINE_JSON.
"""
import argparse
import json
import os
import sys


def offline_rmse(path, dim):
    """the offline RMSE of action dim `dim` in impute_dataset's --json, or None"""
    with open(path) as f:
        doc = json.load(f)
    for result in doc.get("results", [doc]):
        per_dim = result.get("rmse_per_dim")
        if isinstance(per_dim, list) and dim < len(per_dim):
            return per_dim[dim]
        if isinstance(per_dim, dict) and str(dim) in per_dim:
            return per_dim[str(dim)]
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bag", required=True)
    parser.add_argument("--spec", required=True)
    parser.add_argument("--dims", required=True, help="dropped 0-based dims, comma-separated")
    parser.add_argument("--out", required=True)
    parser.add_argument("runs", nargs="+", help="MODE=MONITOR_JSON=OFFLINE_JSON")
    args = parser.parse_args()
    dims = [int(d) for d in args.dims.split(",")]
    rows, runs = [], {}
    for run in args.runs:
        mode, monitor_path, offline_path = run.split("=", 2)
        with open(monitor_path) as f:
            monitor = json.load(f)
        joints = list(monitor["joints"])
        runs[mode] = {k: monitor[k] for k in ("ticks", "unmatched", "duplicate_stamps", "unanswered", "matched_by")
                      if k in monitor}
        for dim in dims:
            joint = joints[dim]
            e = monitor["joints"][joint]
            std = e["truth_std"]
            share = (lambda x: x / std if std > 0 else float("nan"))
            rows.append({"mode": mode, "dim": dim, "joint": joint, "imputed": e["imputed"], "std": std,
                         "rmse_repaired": e["rmse_model"], "rmse_hold": e["rmse_hold"], "rmse_zero": e["rmse_zero"],
                         "share_repaired": share(e["rmse_model"]), "share_hold": share(e["rmse_hold"]),
                         "share_zero": share(e["rmse_zero"]), "rmse_offline": offline_rmse(offline_path, dim),
                         "observed_max_abs_error": e["observed_max_abs_error"], "nonfinite": e["nonfinite"],
                         "before_first_observed": e.get("before_first_observed", 0)})
    print(f"{args.bag}, {args.spec}: RMSE on the dropped entries, Nm (share of the channel's std)")
    print(f"{'mode':8} {'joint':13} {'imputed':>7} {'std':>7} {'repaired':>16} {'hold-last':>16} {'zero-fill':>16} "
          f"{'offline':>8}")
    for r in rows:
        cell = (lambda key: f"{r['rmse_' + key]:7.3f} ({r['share_' + key]:5.2f})")
        offline = "" if r["rmse_offline"] is None else f"{r['rmse_offline']:8.3f}"
        print(f"{r['mode']:8} {r['joint']:13} {r['imputed']:7d} {r['std']:7.3f} {cell('repaired'):>16} "
              f"{cell('hold'):>16} {cell('zero'):>16} {offline}")
    for mode, info in runs.items():
        print(f"{mode}: " + ", ".join(f"{k} {v}" for k, v in info.items()))
    tmp = args.out + ".tmp"
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(tmp, "w") as f:
        json.dump({"bag": args.bag, "spec": args.spec, "dims": dims, "rows": rows, "runs": runs}, f, indent=1)
    os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
