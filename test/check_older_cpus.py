#!/usr/bin/env python3
"""The same binaries on CPUs without AVX-512 and without AVX at all, emulated by qemu-user (-cpu
Haswell: AVX2 + FMA, no AVX-512; -cpu Nehalem: SSE4.2 only). QEMU's emulator has no AVX-512, so a
single AVX-512 instruction outside the avx512 family (a stray -march=native, or a linker-merged copy
of an inline function) would kill the process with SIGILL. On each CPU the widest family it has is
chosen, the families it lacks are refused by name, the GEMM tests pass for the families it has and
report the others as not run, and a tool pipeline (MuJoCo rollout, corruption, CORIMP fit) runs."""
import json
import os
import pathlib
import subprocess
import sys

from check_lib import Checklist, argument_parser, parse_arguments

CPUS = {"Haswell": ("avx2", ["avx512"]), "Nehalem": ("generic", ["avx2", "avx512"])}
SGEMM_FILTER = "*EdgeShapes*:*HonoursBeta*:*TwoThreadsGiveTheSameBitsAsOne/*:*AgreesWithBlas/*"
check = Checklist()


def emulated(cpu, *command, kernel=None):
    env = dict(os.environ)
    env.pop("CORIMP_KERNEL", None)
    # This machine pins OpenBLAS to its Haswell kernels; the emulated CPU gets its own core type (the
    # references in test_sgemm call cblas_sgemm, whose Haswell kernels would not run on a Nehalem).
    env["OPENBLAS_CORETYPE"] = cpu
    if kernel is not None:
        env["CORIMP_KERNEL"] = kernel
    result = subprocess.run(["qemu-x86_64", "-cpu", cpu, *map(str, command)], capture_output=True, text=True,
                            env=env, timeout=600)
    # qemu warns about host CPUID bits it cannot emulate; those lines are not the program's
    result.stderr = "\n".join(l for l in result.stderr.splitlines() if not l.startswith("qemu-x86_64: warning"))
    return result


def main():
    parser = argument_parser()
    parser.add_argument("--test-sgemm", type=pathlib.Path, required=True)
    args = parse_arguments(parser)
    args.bin, args.work = pathlib.Path(args.bin), pathlib.Path(args.work)

    for cpu, (widest, lacking) in CPUS.items():
        result = emulated(cpu, args.bin / "dataset_info", "--version")
        check(result.returncode == 0 and f"kernel {widest} (" in result.stdout,
              f"-cpu {cpu}: the widest family it has is chosen: {result.stdout.strip()!r} {result.stderr[-200:]}")
        for kernel in lacking:
            result = emulated(cpu, args.bin / "dataset_info", "--version", kernel=kernel)
            lines = result.stderr.strip().splitlines()
            check(result.returncode == 1 and len(lines) == 1 and f"cannot run the {kernel} kernel" in lines[0],
                  f"-cpu {cpu}: CORIMP_KERNEL={kernel} is refused in one line: {lines}")

        result = emulated(cpu, args.test_sgemm, f"--gtest_filter={SGEMM_FILTER}")
        out = result.stdout
        check(result.returncode == 0 and "[  PASSED  ]" in out,
              f"-cpu {cpu}: test_sgemm passes (rc {result.returncode}) {result.stderr[-300:]}")
        for kernel in lacking:
            check(f"{kernel} not run: this CPU lacks it" in out and f"OK ] Families/SgemmKernel.HonoursBeta/{kernel}" not in out,
                  f"-cpu {cpu}: {kernel} reported as not run, never as passed")
        check(f"OK ] Families/SgemmKernel.HonoursBeta/{widest}" in out, f"-cpu {cpu}: {widest} tested")

        data, gappy = args.work / f"gait-{cpu}.hdf5", args.work / f"gappy-{cpu}.hdf5"
        steps = [
            [args.bin / "gait_dataset", "--env", "hopper", "--steps", "300", "--seed", "1", data],
            [args.bin / "corrupt_dataset", data, gappy, "--dims", "1", "--rate", "0.3", "--seed", "2"],
            [args.bin / "impute_dataset", gappy, args.work / f"repaired-{cpu}.hdf5", "--method", "corimp", "--truth",
             data, "--hidden", "32", "--max-epochs", "3", "--json", args.work / f"{cpu}.json"],
        ]
        for command in steps:
            result = emulated(cpu, *command)
            check(result.returncode == 0, f"-cpu {cpu}: {command[0].name} runs (rc {result.returncode}) "
                  f"{result.stderr.strip()[-200:]}")
            if result.returncode != 0:
                break
        else:
            report = json.loads((args.work / f"{cpu}.json").read_text())
            check("corimp" in json.dumps(report), f"-cpu {cpu}: impute_dataset reports its RMSE")

    return check.exit_code("all emulated-CPU checks passed")


if __name__ == "__main__":
    sys.exit(main())
