#!/usr/bin/env python3
"""The CPU kernel family is chosen at run time: every tool's --version names the one in use; the widest
one the CPU has is the default; CORIMP_KERNEL forces each family the CPU has (and the numbers it gives
are the same within float tolerance); a family the CPU lacks, or an unknown name, is a one-line error
and exit 1 before any work."""
import json
import os
import pathlib
import re
import subprocess
import sys

import h5py
import numpy as np

from check_lib import Checklist, parse_arguments

TOOLS = ["dataset_info", "corrupt_dataset", "impute_dataset", "dcor_matrix", "gait_dataset", "bag_to_hdf5",
         "train_agent", "evaluate_policy", "make_dataset"]
check = Checklist()


def cpu_kernels():
    flags = set()
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    kernels = ["generic"]
    if {"avx2", "fma"} <= flags:
        kernels.append("avx2")
        if "avx512f" in flags:
            kernels.append("avx512")
    return kernels


def run(binary, *args, kernel=None):
    env = dict(os.environ)
    env.pop("CORIMP_KERNEL", None)
    if kernel is not None:
        env["CORIMP_KERNEL"] = kernel
    return subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, env=env)


def main():
    args = parse_arguments()
    args.bin, args.work = pathlib.Path(args.bin), pathlib.Path(args.work)
    have = cpu_kernels()
    print("this CPU runs:", ", ".join(have))
    for kernel in ["generic", "avx2", "avx512"]:
        if kernel not in have:
            print(f"not run: {kernel} (this CPU lacks it; only its refusal is checked)")

    for tool in TOOLS:
        result = run(args.bin / tool, "--version")
        check(result.returncode == 0 and re.fullmatch(rf"corimp \S+, kernel {have[-1]} \(.+\)\n", result.stdout),
              f"{tool} --version names the widest kernel: {result.stdout.strip()!r}")

    for kernel in have:
        result = run(args.bin / "dataset_info", "--version", kernel=kernel)
        check(result.returncode == 0 and f"kernel {kernel} (" in result.stdout,
              f"CORIMP_KERNEL={kernel} is used: {result.stdout.strip()!r}")
    for bad in ["avx9", "AVX2", "native"] + [k for k in ["avx2", "avx512"] if k not in have]:
        result = run(args.bin / "dataset_info", "--version", kernel=bad)
        lines = result.stderr.strip().splitlines()
        check(result.returncode == 1 and len(lines) == 1 and "CORIMP_KERNEL" in lines[0] and result.stdout == "",
              f"CORIMP_KERNEL={bad} is refused in one line: {lines}")

    # The same small training run under every family: the same numbers within float tolerance.
    data = args.work / "gait.hdf5"
    subprocess.run([str(args.bin / "gait_dataset"), "--env", "hopper", "--steps", "600", "--seed", "1", str(data)],
                   check=True, capture_output=True)
    gappy = args.work / "gappy.hdf5"
    subprocess.run([str(args.bin / "corrupt_dataset"), str(data), str(gappy), "--dims", "1", "--rate", "0.3",
                    "--seed", "2"], check=True, capture_output=True)
    rmse = {}
    for kernel in have:
        result = run(args.bin / "impute_dataset", gappy, args.work / f"repaired-{kernel}.hdf5", "--method", "corimp",
                     "--truth", data, "--hidden", "64", "--max-epochs", "20",
                     "--json", args.work / f"{kernel}.json", kernel=kernel)
        check(result.returncode == 0, f"impute_dataset runs under {kernel}: {result.stderr.strip()[-200:]}")
        if result.returncode == 0:
            rmse[kernel] = json.loads((args.work / f"{kernel}.json").read_text())
    if len(rmse) > 1:
        def first_number(report):
            text = json.dumps(report)
            return [float(x) for x in re.findall(r'"rmse[^"]*": ([0-9.eE+-]+)', text)]
        base = first_number(rmse["generic"])
        for kernel, report in rmse.items():
            values = first_number(report)
            check(len(values) == len(base) and len(base) > 0 and
                  all(abs(a - b) <= 1e-3 * max(1.0, abs(b)) for a, b in zip(values, base)),
                  f"{kernel} gives generic's RMSE within 1e-3: {values} vs {base}")

    # Inference alone, every repaired entry: one model (fitted under generic) fills the gaps under every family.
    # The families differ only in the order of each dot product's float additions, whose error is at most
    # n * 2^-24 of the sum of |terms| for n terms (Higham's gamma_n); over three layers of fan-in <= 64 and inputs
    # and weights of order one that bounds an output's difference by 3 * 64 * 2^-24 * 16 (a margin of 16 for the
    # sums of |terms| beyond 1): 1.1e-4 of the output's scale.
    model = args.work / "generic-model.h5"
    run(args.bin / "impute_dataset", gappy, args.work / "fitted.hdf5", "--method", "corimp", "--hidden", "64",
        "--max-epochs", "5", "--model-out", model, kernel="generic")
    repaired = {}
    for kernel in have:
        out = args.work / f"inferred-{kernel}.hdf5"
        result = run(args.bin / "impute_dataset", gappy, out, "--model", model, kernel=kernel)
        check(result.returncode == 0, f"impute_dataset --model runs under {kernel}: {result.stderr.strip()[-200:]}")
        if result.returncode == 0:
            with h5py.File(out) as f:
                repaired[kernel] = (f["actions"][:].astype(np.float64), f["action_mask"][:] == 0)
    if "generic" in repaired:
        base, missing = repaired["generic"]
        tolerance = 3 * 64 * 2.0 ** -24 * 16 * max(1.0, float(np.abs(base[missing]).max()))
        for kernel, (values, _) in repaired.items():
            worst = float(np.abs(values[missing] - base[missing]).max())
            check(worst <= tolerance and np.array_equal(values[~missing], base[~missing]),
                  f"{kernel}: every one of {int(missing.sum())} filled entries within {tolerance:.2g} of generic's "
                  f"(worst {worst:.2g}), observed ones the same")

    return check.exit_code("all kernel-choice checks passed")


if __name__ == "__main__":
    sys.exit(main())
