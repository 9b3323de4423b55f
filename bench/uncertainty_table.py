#!/usr/bin/env python3
"""The table of bench/uncertainty_campaign.sh: per dataset and drop-out, each variant's RMSE over the missing
entries, its ratio to the paper's CORIMP on the same file, and for the variants with sigma their calibration.

    /usr/bin/python3 bench/uncertainty_table.py OUT [--csv FILE]
"""
import argparse
import csv
import glob
import json
import os

VARIANTS = ["corimp", "ctx", "ctx_sigma", "ctx_sigma_partial"]


def load(out):
    rows = {}
    for path in sorted(glob.glob(os.path.join(out, "imputed", "*.json"))):
        name = os.path.basename(path)[:-5]
        variant = next(v for v in sorted(VARIANTS, key=len, reverse=True) if name.endswith("-" + v))
        case = name[: -len(variant) - 1]
        with open(path) as f:
            result = json.load(f)["results"][0]
        rows.setdefault(case, {})[variant] = result
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--csv")
    args = parser.parse_args()
    rows = load(args.out)
    table = []
    print("| data, drop-out | CORIMP | ctx | ctx + sigma | ctx + sigma + partial rows | best / CORIMP "
          "| within 1 / 2 sigma | RMSE 10% most / least certain |")
    print("|---|---|---|---|---|---|---|---|")
    for case, variants in rows.items():
        rmse = {v: variants[v]["rmse"] for v in VARIANTS if v in variants}
        if "ctx" not in rmse and "ctx_sigma" in rmse:
            rmse["ctx"] = rmse["ctx_sigma"]  # the same mean network, bit for bit
        ours = [rmse[v] for v in ("ctx_sigma", "ctx_sigma_partial") if v in rmse]
        ratio = min(ours) / rmse["corimp"] if ours and "corimp" in rmse else float("nan")
        calibration = [variants[v].get("calibration") for v in ("ctx_sigma", "ctx_sigma_partial") if v in variants]
        cells = " / ".join(f"{100 * c['within_1std']:.0f}% / {100 * c['within_2std']:.0f}%" for c in calibration if c)
        certain = " ; ".join(f"{c['rmse_most_certain']:.3f} / {c['rmse_least_certain']:.3f}" for c in calibration if c)
        fmt = lambda v: f"{rmse[v]:.4f}" if v in rmse else "-"
        print(f"| {case} | {' | '.join(fmt(v) for v in VARIANTS)} | {ratio:.3f} | {cells} | {certain} |")
        for v in VARIANTS:
            if v not in variants:
                continue
            c = variants[v].get("calibration") or {}
            table.append({"case": case, "variant": v, "rmse": rmse[v], "fit_seconds": variants[v]["fit_seconds"],
                          "ratio_to_corimp": rmse[v] / rmse["corimp"] if "corimp" in rmse else "",
                          **{k: c.get(k, "") for k in ("within_1std", "within_2std", "rmse_most_certain",
                                                      "rmse_least_certain", "mean_std")}})
    print("\n(sigma columns: ctx + sigma / ctx + sigma + partial rows)")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(table[0]))
            writer.writeheader()
            writer.writerows(table)


if __name__ == "__main__":
    main()
