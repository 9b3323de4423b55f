#!/usr/bin/env python3
"""Bad input to every tool: a clear one-line error naming the problem, a non-zero exit, and no
output file (nor temporary file) left behind. Also: every tool answers --help."""
import os
import time

import h5py
import numpy as np

from check_lib import check, expect_failure, parse_arguments, path_in, refusal, run, tool

TOOLS = ["dataset_info", "corrupt_dataset", "impute_dataset", "dcor_matrix"]


def write(path, n=50, obs_rows=None, mask_shape=None, nan_obs=False, drop=None):
    rng = np.random.default_rng(1)
    obs = rng.standard_normal((obs_rows or n, 4)).astype(np.float32)
    if nan_obs:
        obs[7, 2] = np.nan
    with h5py.File(path, "w") as f:
        f["observations"] = obs
        f["actions"] = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        f["rewards"] = np.ones(n, np.float32)
        f["terminals"] = np.zeros(n, bool)
        f["timeouts"] = np.zeros(n, bool)
        if mask_shape:
            f["action_mask"] = np.ones(mask_shape, np.uint8)
        if drop:
            del f[drop]
    return path


def main():
    args = parse_arguments()
    w = path_in(args.work)

    for name in TOOLS:
        check("Usage" in tool(args.bin, name, "--help").stdout, f"{name} --help")

    good = write(w("good.hdf5"))
    out = w("out.hdf5")
    cases = [
        ("no such file", w("absent.hdf5")),
        ("is a directory", args.work),
        ("missing key 'rewards'", write(w("no_rewards.hdf5"), drop="rewards")),
        ("'actions' has 50 rows, 'observations' has 60", write(w("rows.hdf5"), obs_rows=60)),
        ("'action_mask' has shape (50, 2)", write(w("mask.hdf5"), mask_shape=(50, 2))),
        ("'observations' holds NaN or inf at row 7", write(w("nan.hdf5"), nan_obs=True)),
    ]
    for fragment, path in cases:
        expect_failure(args.bin, fragment, "dataset_info", path)
        expect_failure(args.bin, fragment, "corrupt_dataset", path, out, "--dims", "1", output=out)
        expect_failure(args.bin, fragment, "impute_dataset", path, out, output=out)
        expect_failure(args.bin, fragment, "dcor_matrix", path)

    expect_failure(args.bin, "unknown imputation method 'magic'", "impute_dataset", good, out, "--method", "magic",
                   output=out)
    # a setting that breaks its table rule is refused before any work, whichever method reads it
    expect_failure(args.bin, "hidden (--hidden) must be positive, got 0", "impute_dataset", good, out, "--method",
                   "mean", "--hidden", "0", output=out)
    expect_failure(args.bin, "uncertainty (--uncertainty) is 'bayes', expected one of none, gaussian, ensemble",
                   "impute_dataset", good, out, "--uncertainty", "bayes", output=out)
    expect_failure(args.bin, "context_lr (--context-lr) must be a finite number, not negative, got nan",
                   "impute_dataset", good, out, "--method", "corimp_ctx", "--context-lr", "nan", output=out)
    expect_failure(args.bin, "give --dims C or --dim-list", "corrupt_dataset", good, out, output=out)
    expect_failure(args.bin, "missing dim 5 is out of range 0..2", "corrupt_dataset", good, out, "--dim-list", "5",
                   output=out)
    expect_failure(args.bin, "asked for 4 of 3 action dims", "corrupt_dataset", good, out, "--dims", "4", output=out)
    expect_failure(args.bin, "ground truth has 20 x 3 actions", "impute_dataset", good, out, "--truth",
                   write(w("truth20.hdf5"), n=20), output=out)
    expect_failure(args.bin, "is a directory", "corrupt_dataset", good, args.work, "--dims", "1")
    expect_failure(args.bin, "does not exist", "corrupt_dataset", good, w("no/dir/out.hdf5"), "--dims", "1")

    # A failed run must not damage an existing output.
    tool(args.bin, "corrupt_dataset", good, out, "--dims", "1")
    before = open(out, "rb").read()
    expect_failure(args.bin, "holds NaN", "corrupt_dataset", w("nan.hdf5"), out, "--dims", "1")
    check(open(out, "rb").read() == before, "a failed run changed the existing output")
    # A model file that once hung impute_dataset for good inside libhdf5 (H5HG_read) is one line and exit 1 once
    # the read watchdog's time is up (CORIMP_READ_TIMEOUT, here 1 s), with nothing written.
    hang = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz", "regressions", "model",
                        "hang_global_heap.h5")
    stuck_out = w("stuck.hdf5")
    start = time.monotonic()
    stuck = tool(args.bin, "impute_dataset", good, stuck_out, "--model", hang, expect=None, timeout=120,
                 env={**os.environ, "CORIMP_READ_TIMEOUT": "1"})
    refusal(stuck, "hang_global_heap.h5: reading it did not finish in 1 s of CPU time",
            "impute_dataset --model (a hanging file)")
    check(time.monotonic() - start < 60, "the watchdog took a minute")
    check(not [e for e in os.listdir(args.work) if e.startswith("stuck.hdf5")], "a stuck read left an output")
    print("tool errors: all one-line, non-zero, nothing left behind")

    # A learned imputer's fit shows progress on stderr by default (epoch, losses, when early stopping
    # ends it); --quiet silences it; the table on stdout is the same either way.
    fit = [os.path.join(args.bin, "impute_dataset"), out, w("repaired.hdf5"), "--method", "corimp", "--hidden", "16",
           "--max-epochs", "3"]
    loud = run(fit)
    quiet = run(fit + ["--quiet"])
    progress = [l for l in loud.stderr.splitlines() if l.startswith("impute_dataset: corimp epoch ")]
    check(progress and "stops at epoch" in progress[0], f"no progress line by default: {loud.stderr!r}")
    check(quiet.stderr == "", f"--quiet still printed: {quiet.stderr!r}")
    strip = lambda text: [l.split()[0] for l in text.splitlines()]  # times differ between runs
    check(strip(loud.stdout) == strip(quiet.stdout), "the table changed with --quiet")
    print("impute_dataset: progress by default, silent with --quiet")


if __name__ == "__main__":
    main()
