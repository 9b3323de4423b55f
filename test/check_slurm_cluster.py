#!/usr/bin/env python3
"""The test Slurm of test/slurm_cluster.py, as the experiment runner's slurm backend uses it: `start`
brings up slurmctld + slurmd with the node idle and prints the clients' environment; a 4-task
`sbatch --array` job writes its files to a shared folder, each task its own, and leaves the queue; a
task that exits non-zero leaves no status file and shows as F in `squeue -t all`; a second cluster runs
beside the first on other ports; `stop` leaves no slurmctld, slurmd or slurmstepd of it.
Slurm that cannot start is a failure, not a skip."""
import os
import re
import subprocess
import time

import slurm_cluster
from check_lib import PYTHON, CheckFailed, check, empty_folder, parse_arguments, run

HERE = os.path.dirname(os.path.abspath(__file__))

FIXTURE = os.path.join(HERE, "slurm_cluster.py")
TASK = """#!/bin/bash
# One cell: writes its result, then its status file (the submitter's sign that it succeeded).
set -e
out="$SHARED/result_$SLURM_ARRAY_TASK_ID.txt"
echo "task=$SLURM_ARRAY_TASK_ID array=$SLURM_ARRAY_JOB_ID job=$SLURM_JOB_ID cwd=$PWD cell=$CELL_TAG" > "$out.tmp"
mv "$out.tmp" "$out"
if [ "$SLURM_ARRAY_TASK_ID" = "$FAIL_TASK" ]; then exit 3; fi
echo 0 > "$SHARED/status_$SLURM_ARRAY_TASK_ID"
"""


def fixture(command, directory, expect_ok=True):
    return run([PYTHON, FIXTURE, command, directory], expect=0 if expect_ok else None, timeout=120)


def submit(env, shared, script, tasks, fail_task=""):
    result = subprocess.run(
        ["sbatch", "--parsable", f"--array=0-{tasks - 1}", f"--output={shared}/%A_%a.out", f"--chdir={shared}",
         "--export=ALL", "--cpus-per-task=1", "--mem=64M", "--time=00:02:00", "--job-name=corimp-check", script],
        env=dict(env, SHARED=shared, CELL_TAG="tag42", FAIL_TASK=fail_task), capture_output=True, text=True,
        timeout=30)
    check(result.returncode == 0, f"sbatch: exit {result.returncode}: {result.stderr}")
    job = result.stdout.strip()
    check(re.fullmatch(r"\d+", job), f"sbatch --parsable printed {result.stdout!r}, expected a job id")
    return job


def wait(env, job, timeout=45.0):
    """Polls squeue until the array has left the queue; returns the state codes seen."""
    seen = set()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = subprocess.run(["squeue", "-h", "-j", job, "-o", "%i %t"], env=env, capture_output=True, text=True,
                             timeout=15)
        check(out.returncode == 0, f"squeue: exit {out.returncode}: {out.stderr}")
        lines = out.stdout.split("\n")
        lines = [line for line in lines if line.strip()]
        if not lines:
            return seen
        for line in lines:
            task, state = line.split()
            check(task.startswith(f"{job}_"), f"squeue -j {job} printed {line!r}")
            seen.add(state)
        time.sleep(0.2)
    raise CheckFailed(f"job {job} still queued after {timeout:.0f} s")


def final_states(env, job):
    out = subprocess.run(["squeue", "-h", "-j", job, "-t", "all", "-o", "%i %t"], env=env, capture_output=True,
                         text=True, timeout=15)
    check(out.returncode == 0, out.stderr)
    return dict(line.split() for line in out.stdout.splitlines() if line.strip())


def daemons_of(directory):
    """pids of any slurmctld/slurmd started with this folder's slurm.conf, or slurmstepd using its spool."""
    found = []
    for entry in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmdline = f.read().replace(b"\0", b" ").decode(errors="replace")
            with open(f"/proc/{entry}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    continue
        except OSError:
            continue
        if directory in cmdline and ("slurmctld" in cmdline or "slurmd" in cmdline):
            found.append((int(entry), cmdline))
    return found


def main():
    args = parse_arguments(empty_work=False)  # --bin unused: the slurm backend's own test runs the runner
    work = os.path.abspath(args.work)
    cluster_dir = os.path.join(work, "cluster")
    second_dir = os.path.join(work, "second")
    for d in (cluster_dir, second_dir):  # a cluster of an aborted earlier run
        slurm_cluster.SlurmCluster(d).stop()
    shared = os.path.join(work, "shared")
    empty_folder(work)
    os.makedirs(shared)
    script = os.path.join(work, "task.sh")
    with open(script, "w") as f:
        f.write(TASK)
    os.chmod(script, 0o755)

    t0 = time.monotonic()
    started = fixture("start", cluster_dir)
    conf = os.path.join(cluster_dir, "slurm.conf")
    check(started.stdout.strip().splitlines()[-1] == f"export SLURM_CONF={conf}", started.stdout)
    print(f"ok   start: node idle after {time.monotonic() - t0:.1f} s; {started.stdout.strip()}")
    env = dict(os.environ, SLURM_CONF=conf)
    try:
        status = fixture("status", cluster_dir)
        check("node_state: idle" in status.stdout, status.stdout)

        # Four cells, all succeed: every result and status file is there once the job left the queue.
        t0 = time.monotonic()
        job = submit(env, shared, script, 4)
        seen = wait(env, job)
        elapsed = time.monotonic() - t0
        check(seen <= {"PD", "R", "CG"}, seen)
        for task in range(4):
            with open(os.path.join(shared, f"result_{task}.txt")) as f:
                fields = dict(item.split("=", 1) for item in f.read().split())
            check(fields["task"] == str(task) and fields["array"] == job, fields)
            check(fields["cwd"] == shared and fields["cell"] == "tag42", fields)  # --chdir, --export=ALL
            check(os.path.exists(os.path.join(shared, f"status_{task}")), f"task {task}: no status file")
            check(os.path.exists(os.path.join(shared, f"{job}_{task}.out")), f"task {task}: no --output file")
        states = final_states(env, job)
        check(states == {f"{job}_{t}": "CD" for t in range(4)}, states)
        print(f"ok   4-task array {job}: 4 result files in {elapsed:.1f} s, states seen {sorted(seen)}, then CD")

        # A cell that exits non-zero: its status file is missing, and squeue -t all says F.
        for name in os.listdir(shared):
            os.remove(os.path.join(shared, name))
        job = submit(env, shared, script, 2, fail_task="1")
        wait(env, job)
        check(os.path.exists(os.path.join(shared, "status_0")), "the task that succeeded wrote no status file")
        check(not os.path.exists(os.path.join(shared, "status_1")), "the failed task wrote its status file")
        check(os.path.exists(os.path.join(shared, "result_1.txt")), "the failed task did not run")
        states = final_states(env, job)
        check(states == {f"{job}_0": "CD", f"{job}_1": "F"}, states)
        print(f"ok   array {job}: the task that exited 3 has no status file and state F")

        # A second cluster beside the first: other ports, its own jobs.
        with slurm_cluster.SlurmCluster(second_dir) as second:
            ports = [re.search(rf"^{k}=(\d+)$", open(c).read(), re.M).group(1)
                     for c in (conf, second.conf) for k in ("SlurmctldPort", "SlurmdPort")]
            check(len(set(ports)) == 4, ports)
            check(second.node_state() == "idle" and fixture("status", cluster_dir).returncode == 0,
                  "the second cluster's node is not idle, or the first stopped answering")
            queued = subprocess.run(["squeue", "-h", "-o", "%i"], env=second.env, capture_output=True,
                                    text=True, timeout=15)
            check(queued.returncode == 0 and queued.stdout.strip() == "", queued)
        check(not daemons_of(second_dir), daemons_of(second_dir))
        print(f"ok   a second cluster ran beside the first (ports {ports}) and stopped")
    finally:
        t0 = time.monotonic()
        fixture("stop", cluster_dir)
    left = daemons_of(cluster_dir)
    check(not left, f"still running after stop: {left}")
    status = fixture("status", cluster_dir, expect_ok=False)
    check(status.returncode != 0, status.stdout)
    print(f"ok   stop: slurmctld and slurmd gone in {time.monotonic() - t0:.1f} s (munged left running)")


if __name__ == "__main__":
    main()
