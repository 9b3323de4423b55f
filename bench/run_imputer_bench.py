"""KNN and MICE: corimp against scikit-learn 1.2 on halfcheetah-shaped actions, in the same run.

Data: 6 action dims driven by 3 latent factors (tanh, like policy efforts), the paper's protocol with
c = 2 dims chosen once and each row masked on them with probability 0.5. Both sides fit and impute the
same rows (scikit-learn's fit_transform); results must agree within 1e-4. Each side runs in its own
process so its peak resident memory (VmHWM) is its own; scikit-learn's includes the Python
interpreter and numpy/scipy/sklearn imports. scikit-learn is skipped at a size where its time,
extrapolated from the previous size (quadratic for KNN, linear for MICE), would exceed 3x the limit,
and stopped at the limit (the speed-up is then printed as a lower bound). KNNImputer runs with its default weights='uniform': with 4 shared dims every pair of rows has a
finite distance, so the 2024 NaN-donor fix that corimp follows changes nothing on this data.

  /usr/bin/python3 bench/run_imputer_bench.py --bench build/bench [--sizes 10000,100000,1000000] [--json out.json]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

import h5py
import numpy as np

TOLERANCE = 1e-4


def halfcheetah_like(rows, seed):
    rng = np.random.default_rng(seed)
    latent = rng.standard_normal((rows, 3))
    mixing = rng.standard_normal((3, 6))
    actions = np.tanh(0.6 * latent @ mixing + 0.2 * rng.standard_normal((rows, 6))).astype(np.float32)
    mask = np.ones((rows, 6), dtype=np.uint8)
    missing_dims = rng.choice(6, size=2, replace=False)
    mask[np.ix_(rng.random(rows) < 0.5, missing_dims)] = 0
    actions[mask == 0] = 0.0
    return actions, mask


def sklearn_child(method, input_path, output_path):
    """Runs in its own process: scikit-learn fit_transform, timed, result written."""
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.experimental import enable_iterative_imputer  # noqa: F401
    from sklearn.impute import IterativeImputer, KNNImputer
    with h5py.File(input_path, "r") as f:
        x = f["actions"][()].astype(np.float64)
        x[f["mask"][()] == 0] = np.nan
    if method == "mice":
        imputer = IterativeImputer(max_iter=10, tol=1e-3)
    else:
        imputer = KNNImputer(n_neighbors=5)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        imputed = imputer.fit_transform(x)
    seconds = time.perf_counter() - start
    with h5py.File(output_path, "w") as f:
        f["imputed"] = imputed
    print(json.dumps({"total_s": seconds, "peak_rss_mib": peak_resident_mib()}))


def peak_resident_mib():
    """VmHWM of this process image (ru_maxrss would include the forking parent's peak)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def run_json(command, timeout):
    completed = subprocess.run(command, check=True, capture_output=True, text=True, timeout=timeout)
    return json.loads(completed.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bench", help="directory holding bench_imputers")
    parser.add_argument("--sizes", default="10000,100000,1000000")
    parser.add_argument("--methods", default="knn,mice")
    parser.add_argument("--sklearn-limit-s", type=float, default=600.0, help="skip sklearn beyond this (predicted)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", help="also write the rows of the table here")
    parser.add_argument("--work", default=None, help="directory for the exchanged HDF5 files")
    parser.add_argument("--sklearn-child", nargs=3, metavar=("METHOD", "INPUT", "OUTPUT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.sklearn_child:
        sklearn_child(*args.sklearn_child)
        return 0
    if not args.bench:
        parser.error("--bench is required")

    work = args.work or tempfile.mkdtemp(prefix="imputer_bench_")
    os.makedirs(work, exist_ok=True)
    sizes = [int(s) for s in args.sizes.split(",")]
    results = []
    print(f"{'method':6s} {'rows':>9s} {'corimp_s':>9s} {'sklearn_s':>10s} {'speedup':>8s} "
          f"{'corimp_MiB':>10s} {'sklearn_MiB':>11s} {'max|diff|':>9s}", flush=True)
    for method in args.methods.split(","):
        previous = None  # (rows, sklearn seconds)
        for rows in sizes:
            actions, mask = halfcheetah_like(rows, args.seed)
            input_path = os.path.join(work, f"actions_{rows}.h5")
            if not os.path.exists(input_path):
                with h5py.File(input_path, "w") as f:
                    f["actions"] = actions
                    f["mask"] = mask
            ours_path = os.path.join(work, f"{method}_{rows}_corimp.h5")
            ours = run_json([os.path.join(args.bench, "bench_imputers"), "--method", method,
                             "--input", input_path, "--output", ours_path], timeout=3600)
            row = {"method": method, "rows": rows, "corimp": ours, "sklearn": None, "speedup": None,
                   "max_abs_diff": None}
            power = 2.0 if method == "knn" else 1.0
            predicted = previous[1] * (rows / previous[0]) ** power if previous else 0.0
            if predicted <= 3.0 * args.sklearn_limit_s:
                theirs_path = os.path.join(work, f"{method}_{rows}_sklearn.h5")
                try:
                    theirs = run_json([sys.executable, os.path.abspath(__file__), "--sklearn-child", method,
                                       input_path, theirs_path], timeout=args.sklearn_limit_s)
                    with h5py.File(ours_path, "r") as a, h5py.File(theirs_path, "r") as b:
                        diff = float(np.max(np.abs(a["imputed"][()].astype(np.float64) - b["imputed"][()])))
                    row.update(sklearn=theirs, speedup=theirs["total_s"] / ours["total_s"], max_abs_diff=diff)
                    previous = (rows, theirs["total_s"])
                except subprocess.TimeoutExpired:
                    row.update(sklearn_timed_out_s=args.sklearn_limit_s,
                               speedup_at_least=args.sklearn_limit_s / ours["total_s"])
                    previous = (rows, args.sklearn_limit_s)
            results.append(row)
            sk = row["sklearn"]
            line = f"{method:6s} {rows:9d} {ours['total_s']:9.3f} "
            if sk:
                line += f"{sk['total_s']:10.3f} {row['speedup']:7.1f}x"
            elif "speedup_at_least" in row:
                line += f"{'>' + str(int(args.sklearn_limit_s)):>10s} >{row['speedup_at_least']:6.0f}x"
            else:
                line += f"{'skipped':>10s} {'-':>8s}"
            line += f" {ours['peak_rss_mib']:10.1f} "
            line += f"{sk['peak_rss_mib']:11.1f} {row['max_abs_diff']:9.2e}" if sk else f"{'-':>11s} {'-':>9s}"
            if sk and row["max_abs_diff"] >= TOLERANCE:
                line += "  RESULTS DIFFER"
            print(line, flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 1 if any(r["max_abs_diff"] is not None and r["max_abs_diff"] >= TOLERANCE for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
