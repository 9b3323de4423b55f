#!/usr/bin/env python3
"""run_experiment --backend slurm on a real single-node Slurm (test/slurm_cluster.py: munge, slurmctld and
slurmd started here and stopped after): the smoke grid's steps run as `sbatch --array` tasks and the table
is the one the local backend gives. Slurm that cannot start is a failure, not a skip."""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import slurm_cluster  # noqa: E402
from check_experiment_runner import SMOKE, compared, table  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    runner = os.path.join(args.bin, "run_experiment")

    local = os.path.join(args.work, "local")
    subprocess.run([runner, "--config", SMOKE, "--out", local], check=True, capture_output=True, timeout=600)
    with slurm_cluster.SlurmCluster(os.path.join(args.work, "slurm")) as cluster:
        out = os.path.join(args.work, "on-slurm")
        result = subprocess.run([runner, "--config", SMOKE, "--out", out, "--backend", "slurm"], env=cluster.env,
                                capture_output=True, text=True, timeout=600)
        assert result.returncode == 0, f"--backend slurm: exit {result.returncode}\n{result.stderr}"
        arrays = [name for name in os.listdir(os.path.join(out, "slurm")) if name.endswith(".sh")]
        assert arrays, "no sbatch array script was written"
        assert compared(table(out)) == compared(table(local)), \
            f"slurm:\n{compared(table(out))}\nlocal:\n{compared(table(local))}"
    print(f"--backend slurm: {len(arrays)} array jobs, the local backend's table: ok")


if __name__ == "__main__":
    sys.exit(main())
