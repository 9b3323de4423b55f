#!/usr/bin/env python3
"""run_experiment --backend slurm on a real single-node Slurm (test/slurm_cluster.py: munge, slurmctld and
slurmd started here and stopped after): the smoke grid's steps run as `sbatch --array` tasks and the table
is the one the local backend gives. Slurm that cannot start is a failure, not a skip."""
import os

import slurm_cluster
from check_experiment_runner import SMOKE, compared, table
from check_lib import check, parse_arguments, tool


def main():
    args = parse_arguments()
    local = os.path.join(args.work, "local")
    tool(args.bin, "run_experiment", "--config", SMOKE, "--out", local, timeout=600)
    with slurm_cluster.SlurmCluster(os.path.join(args.work, "slurm")) as cluster:
        out = os.path.join(args.work, "on-slurm")
        tool(args.bin, "run_experiment", "--config", SMOKE, "--out", out, "--backend", "slurm", env=cluster.env,
             timeout=600)
        arrays = [name for name in os.listdir(os.path.join(out, "slurm")) if name.endswith(".sh")]
        check(arrays, "no sbatch array script was written")
        check(compared(table(out)) == compared(table(local)),
              f"slurm:\n{compared(table(out))}\nlocal:\n{compared(table(local))}")
    print(f"--backend slurm: {len(arrays)} array jobs, the local backend's table: ok")


if __name__ == "__main__":
    main()
