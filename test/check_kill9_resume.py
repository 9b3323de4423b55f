#!/usr/bin/env python3
"""Kill -9 at any moment loses nothing (issue 18). Every long tool — train_agent (td3bc, iql, sac),
impute_dataset (corimp, corimp_ctx), make_dataset, bag_to_hdf5, run_experiment — is killed with SIGKILL,
either the moment a temporary output file appears (so the kill lands inside a checkpoint or dataset
write) or at a random time, and run again (with --resume where the tool has it). After every kill each
output is absent or complete and valid (h5py, dataset_info, json, csv); the run that finishes after the
kills gives the same bits as an uninterrupted run of the same seed (every array and attribute of the
actors, checkpoints, replay and datasets; the curve but for its clock columns; the results table).
Then a full disk (a small tmpfs; RLIMIT_FSIZE where mounting is not permitted) gives a one-line error and
leaves the previous checkpoint, curve and outputs as they were.

ctest runs one kill per tool (small sizes, about a minute); bench/kill9_campaign.sh runs --kills 20 and
prints the table."""
import csv
import glob
import json
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

import check_lib
from check_lib import argument_parser, check, parse_arguments, run

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SMOKE = os.path.join(ROOT, "config", "experiment_smoke.yaml")
# Columns that differ between two runs of the same seed: clocks, and the command line (which names --resume).
CLOCK_COLUMNS = {"wall_seconds", "steps_per_second"}
RUN_TABLE_COLUMNS = ["cell", "env", "quality", "dim_count", "dims", "rate", "pattern", "method", "agent", "seed",
                     "steps", "status", "rmse", "rmse_per_dim", "missing_entries", "final_score", "best_score"]
VARYING_ATTRIBUTES = {"source", "loop/command", "loop/wall_seconds", "command"}
VARYING_JSON_KEYS = CLOCK_COLUMNS | {"command", "fit_seconds", "impute_seconds", "rows_per_second", "seconds",
                                     "messages_per_second"}


def varying_key(key):
    """A clock reading (e.g. an imputer fit's train_seconds) or the command line: differs between runs."""
    return key in VARYING_JSON_KEYS or key.endswith("_seconds") or key.endswith("_per_second")


def is_temp(name):
    return ".tmp-" in name


# ---------------------------------------------------------------- validity of whatever a kill left


def read_h5(path):
    """Every dataset and attribute of an HDF5 file: raises if it is not complete and readable."""
    arrays, attributes = {}, {}
    with h5py.File(path, "r") as f:
        def visit(name, item):
            if isinstance(item, h5py.Dataset):
                arrays[name] = item[()]
            for key, value in item.attrs.items():
                attributes[f"{name}@{key}"] = value
        for key, value in f.attrs.items():
            attributes["@" + key] = value
        f.visititems(visit)
    return arrays, attributes


def check_valid(args, path):
    """An output file that exists must be complete: returns an error text or None."""
    name = os.path.basename(path)
    try:
        if name.endswith(".h5") or name.endswith(".hdf5"):
            read_h5(path)
            if name.endswith(".hdf5"):  # a dataset: the tools' own reader must take it too
                result = subprocess.run([os.path.join(args.bin, "dataset_info"), path], capture_output=True,
                                        text=True)
                if result.returncode != 0:
                    return f"dataset_info: {result.stderr.strip()}"
        elif name.endswith(".json"):
            with open(path) as f:
                json.load(f)
        elif name.endswith(".csv"):
            with open(path, newline="") as f:
                rows = list(csv.reader(f))
            if not rows or any(len(row) != len(rows[0]) for row in rows):
                return "empty, or rows of different lengths"
    except Exception as e:  # noqa: BLE001 - any failure to read is the finding
        return f"{type(e).__name__}: {e}"
    return None


def invalid_outputs(args, root):
    """Every file under `root` (temporary files aside) that is not complete and valid."""
    bad = []
    for folder, _, names in os.walk(root):
        for name in names:
            path = os.path.join(folder, name)
            if not is_temp(name):
                error = check_valid(args, path)
                if error:
                    bad.append(f"{os.path.relpath(path, root)}: {error}")
    return bad


def temp_files(root):
    return [os.path.join(f, n) for f, _, names in os.walk(root) for n in names if is_temp(n)]


# ---------------------------------------------------------------- bit comparison of finished runs


def same_h5(a, b, what, rename=lambda value: value):
    arrays_a, attrs_a = read_h5(a)
    arrays_b, attrs_b = read_h5(b)
    attrs_a = {k: rename(v) for k, v in attrs_a.items()}
    if sorted(arrays_a) != sorted(arrays_b):
        return f"{what}: datasets {sorted(arrays_a)} vs {sorted(arrays_b)}"
    for key, value in arrays_a.items():
        other = arrays_b[key]
        if value.dtype != other.dtype or value.shape != other.shape or value.tobytes() != other.tobytes():
            return f"{what}: dataset {key} differs"
    keep = lambda attrs: {k: v for k, v in attrs.items() if k.split("@")[-1] not in VARYING_ATTRIBUTES}
    a_kept, b_kept = keep(attrs_a), keep(attrs_b)
    if a_kept.keys() != b_kept.keys():
        return f"{what}: attributes {sorted(a_kept.keys() ^ b_kept.keys())} in one only"
    for key in a_kept:
        if not np.array_equal(np.asarray(a_kept[key]), np.asarray(b_kept[key])):
            return f"{what}: attribute {key} is {a_kept[key]!r}, uninterrupted {b_kept[key]!r}"
    return None


def same_curve(a, b, what):
    def rows(path):
        with open(path, newline="") as f:
            return [{k: v for k, v in row.items() if k not in CLOCK_COLUMNS} for row in csv.DictReader(f)]
    ra, rb = rows(a), rows(b)
    return None if ra == rb else f"{what}: {len(ra)} rows vs {len(rb)}, first difference " + \
        str(next(((x, y) for x, y in zip(ra, rb) if x != y), "in length"))


def same_json(a, b, what, rename=lambda value: value):
    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if not varying_key(k)}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return rename(value)
    with open(a) as fa, open(b) as fb:
        ja, jb = strip(json.load(fa)), strip(json.load(fb))
    return None if ja == jb else f"{what}: {str(ja)[:300]} vs {str(jb)[:300]}"


def same_tree(run, reference):
    """Every file of the uninterrupted `reference` run exists in `run` with the same content (clocks aside, and
    the run's folder named as the reference's)."""
    def rename(value):
        if isinstance(value, bytes):
            return value.replace(run.encode(), reference.encode())
        return value.replace(run, reference) if isinstance(value, str) else value
    for folder, _, names in os.walk(reference):
        for name in names:
            ref = os.path.join(folder, name)
            rel = os.path.relpath(ref, reference)
            if is_temp(name):
                continue
            got = os.path.join(run, rel)
            if not os.path.exists(got):
                return f"{rel}: missing"
            if name.endswith((".h5", ".hdf5")):
                error = same_h5(got, ref, rel, rename)
            elif name.endswith(".csv"):
                error = same_curve(got, ref, rel)
            elif name.endswith(".json"):
                error = same_json(got, ref, rel, rename)
            else:
                continue
            if error:
                return error
    return None


# ---------------------------------------------------------------- the jobs


class Job:
    """One tool's run: argv(dest, resume) runs it into the folder `dest`; `compare(dest, reference)`
    says how a finished run differs from the uninterrupted one (None: the same bits)."""

    def __init__(self, name, argv, resumable, compare=same_tree):
        self.name, self.argv, self.resumable, self.compare = name, argv, resumable, compare


def make_train(args, algo, steps, *extra):
    """train_agent's command into a folder: evaluations every 50 steps, checkpoints every 20."""
    def argv(dest, resume):
        command = [os.path.join(args.bin, "train_agent"), "--algo", algo, "--env", "hopper", "--steps", str(steps),
                   "--seed", "3", "--eval-every", "50", "--eval-episodes", "1", "--checkpoint-every", "20", "--out",
                   dest, *extra]
        return command + (["--resume"] if resume else [])
    return argv


def sac_train(train, steps=300):
    return train("sac", steps, "--warmup", "50", "--sac-hidden", "32,32", "--replay-size", "5000")


def make_jobs(args, inputs):
    b = lambda tool: os.path.join(args.bin, tool)

    train = lambda *a: make_train(args, *a)

    def offline(algo):
        return train(algo, 200, "--data", inputs["gappy"], f"--{algo}-batch", "64")

    def impute(method, *extra):
        def argv(dest, resume):
            os.makedirs(dest, exist_ok=True)
            return [b("impute_dataset"), inputs["gappy"], os.path.join(dest, "repaired.hdf5"), "--method", method,
                    "--truth", inputs["clean"], "--model-out", os.path.join(dest, "model.h5"), "--json",
                    os.path.join(dest, "rmse.json"), "--max-epochs", "15", "--hidden", "64", "--quiet", *extra]
        return argv

    def make_dataset(dest, resume):
        os.makedirs(dest, exist_ok=True)
        return [b("make_dataset"), "--env", "hopper", "--quality", "medium", "--size", "10000", "--seed", "5",
                "--json", os.path.join(dest, "summary.json"), os.path.join(dest, "hopper.hdf5")]

    def bag_to_hdf5(dest, resume):
        os.makedirs(dest, exist_ok=True)
        return [b("bag_to_hdf5"), inputs["bag"], "-o", os.path.join(dest, "bag.hdf5"), "--config",
                inputs["bag_config"], "--json", os.path.join(dest, "report.json"), "--quiet"]

    def experiment(dest, resume):
        return [b("run_experiment"), "--config", SMOKE, "--out", dest, "--quiet"] + (["--resume"] if resume else [])

    def same_table(dest, reference):
        def table(path):
            with open(os.path.join(path, "results.csv"), newline="") as f:
                return [{k: row[k] for k in RUN_TABLE_COLUMNS} for row in csv.DictReader(f)]
        if table(dest) != table(reference):
            return f"results.csv: {table(dest)} vs {table(reference)}"
        for actor in glob.glob(os.path.join(reference, "runs", "*", "actor_final.h5")):
            error = same_h5(os.path.join(dest, os.path.relpath(actor, reference)), actor, "actor_final.h5")
            if error:
                return error
        return None

    return [
        Job("train_agent td3bc", offline("td3bc"), True),
        Job("train_agent iql", offline("iql"), True),
        Job("train_agent sac", sac_train(train), True),
        Job("impute_dataset corimp", impute("corimp"), False),
        Job("impute_dataset corimp_ctx", impute("corimp_ctx", "--context", "transition"), False),
        Job("make_dataset", make_dataset, False),
        Job("bag_to_hdf5", bag_to_hdf5, False),
        Job("run_experiment", experiment, True, compare=same_table),
    ]


# ---------------------------------------------------------------- inputs


def make_inputs(args, work):
    inputs = {"clean": os.path.join(work, "clean.hdf5"), "gappy": os.path.join(work, "gappy.hdf5")}
    check_lib.tool(args.bin, "make_dataset", "--env", "hopper", "--quality", "medium", "--size", 3000, "--seed", 1,
                   inputs["clean"])
    check_lib.tool(args.bin, "corrupt_dataset", inputs["clean"], inputs["gappy"], "--dims", 1, "--rate", 0.5,
                   "--seed", 2)
    inputs["bag"], inputs["bag_config"] = write_bag(work)
    return inputs


def write_bag(work):
    """A 3-joint robot: joint_states at 100 Hz and a Float64 command per joint (90% of them), 40 s of data."""
    import genpy
    import rosbag
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    path = os.path.join(work, "robot.bag")
    rng = np.random.default_rng(0)
    joints = ["a", "b", "c"]
    with rosbag.Bag(path, "w") as bag:
        for i in range(4000):
            t = genpy.Time.from_sec(1.0 + i * 0.01)
            state = JointState()
            state.header.stamp = t
            state.name = joints
            state.position = list(np.sin(0.01 * i + np.arange(3)))
            state.velocity = list(np.cos(0.01 * i + np.arange(3)))
            bag.write("/joint_states", state, t)
            for j, joint in enumerate(joints):
                if rng.random() < 0.9:
                    command = Float64()
                    command.data = float(np.sin(0.02 * i + j))
                    bag.write(f"/{joint}/command", command, t)
    config = os.path.join(work, "bag.yaml")
    with open(config, "w") as f:
        f.write("joints: [a, b, c]\nrate: 50\nstale_after: 0.05\n"
                "actions:\n  topic_pattern: /{joint}/command\n")
    return path, config


# ---------------------------------------------------------------- kill and resume


def start(argv, log):
    # A session of its own, so a kill of the group also takes a runner's step processes.
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def kill_run(argv, dest, mode, rng, duration, log):
    """Runs argv and SIGKILLs it after a random share of the uninterrupted run's `duration`: at once
    ('random'), or ('write') as soon as a temporary file is open under dest (a checkpoint, curve or dataset
    being written). Returns (killed, landed_in_write, exit code if it finished first)."""
    process = start(argv, log)
    deadline = time.time() + rng.uniform(0.2, 0.9) * duration
    while process.poll() is None:
        if time.time() >= deadline and (mode == "random" or (os.path.isdir(dest) and temp_files(dest))):
            break
        time.sleep(0.0005 if time.time() >= deadline else 0.005)
    if process.poll() is not None:
        return False, False, process.returncode
    try:  # the process alone (a runner's steps notice, checkpoint and stop) or its whole group (they die too)
        if rng.random() < 0.5:
            os.killpg(process.pid, signal.SIGKILL)
        else:
            process.send_signal(signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.wait()
    wait_for_group(process.pid)
    return True, bool(temp_files(dest)), None


def wait_for_group(pgid, timeout=60):
    """Until no process of the killed session is left (a runner's steps stop when it dies)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    os.killpg(pgid, signal.SIGKILL)


def run_to_end(argv, log):
    process = start(argv, log)
    process.wait()
    return process.returncode


class Tally:
    def __init__(self, name):
        self.name, self.kills, self.in_write, self.resumes, self.chains = name, 0, 0, 0, 0
        self.invalid, self.differ = [], []


def campaign(args, job, work, kills, rng):
    """`kills` SIGKILLs of job, in chains: start fresh, kill, re-run (kill again, sometimes), until a run
    ends; then compare with the uninterrupted reference."""
    tally = Tally(job.name)
    slug = job.name.replace(" ", "_")
    reference = os.path.join(work, slug, "reference")
    log_path = os.path.join(work, slug + ".log")
    with open(log_path, "w") as log:
        started = time.time()
        check(run_to_end(job.argv(reference, False), log) == 0, f"{job.name}: reference failed, see {log_path}")
        duration = time.time() - started
        chain = 0
        while tally.kills < kills:
            dest = os.path.join(work, slug, f"chain{chain}")
            chain += 1
            resume = False
            chain_kills = 0
            max_chain = 1 if kills == 1 else rng.choice([1, 1, 2, 3])
            while True:
                if tally.kills < kills and chain_kills < max_chain:
                    mode = "write" if kills == 1 or tally.kills % 2 == 0 else "random"
                    killed, in_write, code = kill_run(job.argv(dest, resume), dest, mode, rng, duration, log)
                else:
                    killed, in_write, code = False, False, run_to_end(job.argv(dest, resume), log)
                if not killed:
                    check(code == 0, f"{job.name}: exit {code} after {chain_kills} kills, see {log_path}")
                    break
                tally.kills += 1
                tally.in_write += in_write
                chain_kills += 1
                tally.invalid += [f"after kill {tally.kills}: {e}" for e in invalid_outputs(args, dest)]
                tally.resumes += 1
                resume = job.resumable
            tally.chains += 1
            tally.invalid += [f"finished run: {e}" for e in invalid_outputs(args, dest)]
            difference = job.compare(dest, reference)
            if difference:
                tally.differ.append(f"chain {chain - 1} ({chain_kills} kills): {difference}")
            shutil.rmtree(dest, ignore_errors=True)
    return tally


def check_replay_pairing(args, work):
    """The moments between checkpoint() writing checkpoint.h5 and renaming replay.h5.new (too short for a
    random kill to find), made by hand on a SAC run stopped at step 150: a replay.h5.new of the checkpoint's
    step is taken (and renamed), one of another step (an unfinished checkpoint's) dropped. Both resume to
    the uninterrupted run's bits."""
    reference = os.path.join(work, "train_agent_sac", "reference")
    for case in ["of the checkpoint's step", "of another step"]:
        dest = os.path.join(work, "replay_pairing")
        shutil.rmtree(dest, ignore_errors=True)
        command = lambda steps, resume: sac_train(lambda *a: make_train(args, *a), steps)(dest, resume)
        run(command(150, False))
        pending = os.path.join(dest, "replay.h5.new")
        if case == "of the checkpoint's step":
            os.rename(os.path.join(dest, "replay.h5"), pending)
        else:
            shutil.copy(os.path.join(reference, "replay.h5"), pending)  # step 300's
        resumed = run(command(300, True))
        check("at step 150" in resumed.stderr, resumed.stderr)
        check("not bit-identical" not in resumed.stderr, resumed.stderr)
        check(not os.path.exists(pending) and os.path.exists(os.path.join(dest, "replay.h5")),
              f"replay.h5.new {case}: not renamed to replay.h5")
        difference = same_tree(dest, reference)
        check(difference is None, f"replay.h5.new {case}: {difference}")
    print("sac: a replay.h5.new of the checkpoint's step is taken, one of another step dropped; both resume to "
          "the uninterrupted run's bits: ok")


# ---------------------------------------------------------------- full disk


class FullDisk:
    """A small filesystem to write into: a tmpfs, or (if mounting is not permitted) a plain folder whose
    writers run under RLIMIT_FSIZE (a write beyond the limit fails with EFBIG, as one beyond a full disk)."""

    def __init__(self, path, size):
        self.path, self.limit = path, None
        os.makedirs(path, exist_ok=True)
        self.mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", path],
                                      capture_output=True).returncode == 0
        self.how = f"a tmpfs of {size // 1024} KiB" if self.mounted else "RLIMIT_FSIZE (mount not permitted)"

    def fill(self, leave):
        """Leaves `leave` bytes free (about: tmpfs counts whole pages)."""
        if not self.mounted:
            self.limit = leave
            return
        with open(os.path.join(self.path, f"filler{time.time()}"), "wb", buffering=0) as f:
            try:
                f.write(b"\0" * max(shutil.disk_usage(self.path).free - leave, 0))
                if leave == 0:
                    while True:
                        f.write(b"\0" * 4096)
                        f.flush()
            except OSError:
                pass

    def run(self, argv):
        def limit():
            if self.limit is not None:
                signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
                resource.setrlimit(resource.RLIMIT_FSIZE, (self.limit, self.limit))
        return subprocess.run(argv, capture_output=True, text=True, preexec_fn=limit)

    def close(self):
        if self.mounted:
            subprocess.run(["umount", self.path], check=True)


def one_error_line(result, tool, path):
    """The failed run's stderr holds one error line, its last, naming the tool and `path`."""
    errors = [line for line in result.stderr.splitlines() if "error" in line.lower()]
    check(result.returncode == 1, f"{tool}: exit {result.returncode} on a full disk\n{result.stderr}")
    check(len(errors) == 1 and result.stderr.strip().splitlines()[-1] == errors[0], result.stderr)
    check(errors[0].startswith(f"{tool}: error: ") and path in errors[0], errors[0])
    return errors[0]


def check_full_disk(args, work, inputs):
    """A training resumed onto a full disk: one line naming the file, exit 1; the checkpoint and actors of the
    step before untouched, its curve still whole, nothing temporary left; and it resumes from there once
    there is room. A dataset tool: one line, no output."""
    disk = FullDisk(os.path.join(work, "full_disk"), 16 * 1024 * 1024)
    try:
        run_dir = os.path.join(disk.path, "td3bc")
        train = [os.path.join(args.bin, "train_agent"), "--algo", "td3bc", "--env", "hopper", "--data",
                 inputs["gappy"], "--seed", "3", "--eval-every", "10", "--eval-episodes", "1", "--checkpoint-every",
                 "10", "--td3bc-batch", "64", "--out", run_dir]
        first = disk.run(train + ["--steps", "20"])
        check(first.returncode == 0, first.stderr)
        kept = ["checkpoint.h5", "actor_final.h5"]  # actor_best.h5 may take a better step-30 actor
        before = {n: open(os.path.join(run_dir, n), "rb").read() for n in kept + ["curve.csv"]}
        errors = []
        # Room for the curve but not the checkpoint, then no room at all (the curve's write fails first).
        for leave in [len(before["checkpoint.h5"]) // 2, 0]:
            disk.fill(leave)
            failed = disk.run(train + ["--steps", "40", "--resume"])
            errors.append(one_error_line(failed, "train_agent", run_dir))
            check(not temp_files(run_dir), f"temporary files left: {temp_files(run_dir)}")
            for name in kept:
                with open(os.path.join(run_dir, name), "rb") as f:
                    check(f.read() == before[name], f"{name} changed by the run that failed on a full disk")
            with open(os.path.join(run_dir, "curve.csv"), "rb") as f:
                curve = f.read()
            whole = check_valid(args, os.path.join(run_dir, "curve.csv")) is None
            check(curve.startswith(before["curve.csv"]) and whole,
                  f"curve.csv damaged by the run that failed on a full disk:\n{curve}")
        for name in os.listdir(disk.path):
            if name.startswith("filler"):
                os.remove(os.path.join(disk.path, name))
        disk.fill(256 * 1024)  # the dataset's first rows fit, the rest do not
        out = os.path.join(disk.path, "big.hdf5")
        made = disk.run([os.path.join(args.bin, "make_dataset"), "--env", "hopper", "--quality", "medium", "--size",
                         "20000", "--seed", "5", out])
        errors.append(one_error_line(made, "make_dataset", out))
        check(not [n for n in os.listdir(disk.path) if n.startswith("big.hdf5")], os.listdir(disk.path))
        for name in os.listdir(disk.path):
            if name.startswith("filler"):
                os.remove(os.path.join(disk.path, name))
        disk.limit = None
        resumed = disk.run(train + ["--steps", "40", "--resume"])
        check(resumed.returncode == 0 and "at step 20" in resumed.stderr, resumed.stderr)
        print(f"full disk ({disk.how}): one line each ({' | '.join(errors)}); the step-20 checkpoint, actors and "
              "curve intact, nothing temporary left, resumed from step 20 once there was room: ok")
    finally:
        disk.close()


# ---------------------------------------------------------------- main


def main():
    parser = argument_parser(__doc__)
    parser.add_argument("--kills", type=int, default=1, help="SIGKILLs per tool (ctest: 1; the campaign: 20)")
    parser.add_argument("--only", default="", help="comma list of job names to run (default: all)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill times")
    parser.add_argument("--no-full-disk", action="store_true")
    args = parse_arguments(parser)
    rng = random.Random(args.seed)
    inputs = make_inputs(args, args.work)
    jobs = make_jobs(args, inputs)
    if args.only:
        jobs = [j for j in jobs if j.name in args.only.split(",")]
    tallies = []
    for job in jobs:
        started = time.time()
        tally = campaign(args, job, args.work, args.kills, rng)
        tallies.append(tally)
        print(f"{job.name}: {tally.kills} kills ({tally.in_write} inside a write), {tally.resumes} re-runs, "
              f"{tally.chains} finished runs compared, {time.time() - started:.0f} s", flush=True)
        for line in tally.invalid + tally.differ:
            print("   " + line, flush=True)
    if any(t.name == "train_agent sac" for t in tallies):
        check_replay_pairing(args, args.work)
    if not args.no_full_disk:
        check_full_disk(args, args.work, inputs)

    header = f"{'tool':28} {'kills':>5} {'in write':>8} {'resumes':>7} {'outputs valid':>13} {'bit-identical':>13}"
    print("\n" + header + "\n" + "-" * len(header))
    for t in tallies:
        print(f"{t.name:28} {t.kills:5} {t.in_write:8} {t.resumes:7} {'yes' if not t.invalid else 'NO':>13} "
              f"{'yes' if not t.differ else 'NO':>13}")
    failed = [t for t in tallies if t.invalid or t.differ]
    if failed:
        sys.exit(f"kill -9 lost something in: {', '.join(t.name for t in failed)}")


if __name__ == "__main__":
    main()
