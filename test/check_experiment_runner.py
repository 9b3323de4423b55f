#!/usr/bin/env python3
"""run_experiment end to end on the smoke preset (two cells: make_dataset, corrupt, CORIMP, TD3+BC, scored
in MuJoCo): the table and every report figure appear; a re-run needs --resume and then runs nothing;
SIGKILL to the runner while a cell trains, then --resume, gives the table of an uninterrupted run; a cell
whose dataset path is bad is reported failed while the others finish; --background puts the steps at nice 19 in
sessions of their own; --dry-run counts the paper preset's cells and writes nothing; and every bad config (unknown key,
env or method, rate outside [0, 1], too many dims) is one line naming the key, before anything is written."""
import csv
import glob
import os
import signal
import subprocess
import time

from check_lib import PYTHON, check, parse_arguments, path_in, run, tool

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SMOKE = os.path.join(ROOT, "config", "experiment_smoke.yaml")
# Columns that must match between two runs of the same grid (times and paths may differ).
COMPARED = ["cell", "env", "quality", "dim_count", "dims", "rate", "pattern", "method", "agent", "seed", "steps",
            "status", "rmse", "rmse_per_dim", "missing_entries", "final_score", "best_score"]


def runner(args, *flags, expect=0):
    return tool(args.bin, "run_experiment", *flags, expect=expect, timeout=600)


def table(out):
    with open(os.path.join(out, "results.csv"), newline="") as f:
        return list(csv.DictReader(f))


def compared(rows):
    return [{key: row[key] for key in COMPARED} for row in rows]


def smoke_variant(work, name, extra="", steps=300, checkpoint_every=100):
    """The smoke preset with another update count, plus extra grids."""
    with open(SMOKE) as f:
        text = f.read()
    text = text.replace("steps: 300", f"steps: {steps}").replace("checkpoint_every: 100",
                                                                  f"checkpoint_every: {checkpoint_every}")
    path = os.path.join(work, name + ".yaml")
    with open(path, "w") as f:
        f.write(text + extra)
    return path


def processes_using(path):
    """pids whose command line mentions `path` (the runner and its step processes)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                if path.encode() in f.read():
                    pids.append(int(entry))
        except OSError:
            pass
    return pids


def priority_of(pid):
    """(nice, whether it runs in a session other than ours) of a process, or None if it has ended."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()  # from field 3 (state) on
    except OSError:
        return None
    return int(fields[16]), int(fields[3]) != os.getsid(0)


def check_smoke_and_rerun(args, w):
    out = w("smoke")
    runner(args, "--config", SMOKE, "--out", out)
    rows = table(out)
    check([r["method"] for r in rows] == ["oracle", "corimp"], rows)
    check(all(r["status"] == "done" for r in rows), rows)
    corimp = rows[1]
    check(float(corimp["rmse"]) > 0 and len(corimp["dims"].split(";")) == 2, corimp)
    check(all(r["final_score"] and r["best_score"] and float(r["train_hours"]) > 0 for r in rows), rows)
    check(rows[0]["commit"] and rows[0]["version"].startswith("corimp "), rows[0])

    report = os.path.join(out, "report")
    run([PYTHON, os.path.join(ROOT, "scripts", "experiment_report.py"), out, "--out", report, "--bin", args.bin])
    for name in ["report.md", "headline.md", "fig2_score_vs_rate.png", "fig5_dcor.png", "fig6_score_vs_rate_dims.png",
                 "fig7_rmse_box.png", "fig8_bars.png", "fig9_pca.png"]:
        check(os.path.getsize(os.path.join(report, name)) > 0, name)

    # Again: refused without --resume; with it nothing runs and the table stays.
    again = runner(args, "--config", SMOKE, "--out", out, expect=1)
    check("--resume" in again.stderr and len(again.stderr.strip().splitlines()) == 1, again.stderr)
    logs = {p: os.path.getmtime(p) for p in glob.glob(os.path.join(out, "steps", "*", "log.txt"))}
    resumed = runner(args, "--config", SMOKE, "--out", out, "--resume")
    check("0 to run" in resumed.stderr, resumed.stderr)
    check(logs == {p: os.path.getmtime(p) for p in logs}, "a finished step ran again")
    check(compared(table(out)) == compared(rows), "--resume changed the table")
    print("smoke: table, report figures, re-run skips finished steps: ok")
    return rows


def check_kill_and_resume(args, w):
    config = smoke_variant(args.work, "longer", steps=1500, checkpoint_every=100)
    reference = w("reference")
    runner(args, "--config", config, "--out", reference)

    out = w("killed")  # in the background too: the same table, and a step in a session of its own still dies
    process = subprocess.Popen([os.path.join(args.bin, "run_experiment"), "--config", config, "--out", out,
                                "--background"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline:  # until an agent has evaluated twice: mid-training
        curves = glob.glob(os.path.join(out, "runs", "*", "curve.csv"))
        if any(sum(1 for _ in open(c)) >= 3 for c in curves):
            break
        check(process.poll() is None, "the run ended before it could be killed")
        time.sleep(0.05)
    steps = [(pid, priority_of(pid)) for pid in processes_using(out) if pid != process.pid]
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    steps = [(pid, seen) for pid, seen in steps if seen]  # one may have ended in between
    check(steps and all(seen == (19, True) for _, seen in steps),
          f"--background: steps as (nice, own session): {steps}")
    deadline = time.time() + 60
    while processes_using(out) and time.time() < deadline:
        time.sleep(0.1)  # its steps notice the runner died, checkpoint and stop
    check(not processes_using(out), "steps of a killed runner kept running")

    runner(args, "--config", config, "--out", out, "--resume")
    logs = "".join(open(p).read() for p in glob.glob(os.path.join(out, "steps", "train-*", "log.txt")))
    check("resumed" in logs, "no training resumed from its checkpoint")
    check(compared(table(out)) == compared(table(reference)),
          f"killed + resumed:\n{compared(table(out))}\nuninterrupted:\n{compared(table(reference))}")
    print(f"--background ({len(steps)} step processes at nice 19 in their own sessions), SIGKILL mid-training, "
          "then --resume: the uninterrupted table: ok")
    return config, reference


def check_changed_settings(args, w, config, reference):
    """The smoke run resumed with more updates in its YAML: the trainings are made again from scratch (not
    kept, not resumed from their 300-update checkpoints), the data steps are kept, and the table is that of
    a fresh run of the new YAML."""
    out = w("smoke")
    logs = lambda pattern: {p: os.path.getmtime(p) for p in glob.glob(os.path.join(out, "steps", pattern, "log.txt"))}
    data_logs = {**logs("dataset-*"), **logs("corrupt-*"), **logs("impute-*")}
    train_logs = logs("train-*")
    resumed = runner(args, "--config", config, "--out", out, "--resume")
    check(f"{len(train_logs)} to run" in resumed.stderr, resumed.stderr)
    check(data_logs == {**logs("dataset-*"), **logs("corrupt-*"), **logs("impute-*")}, "a data step ran again")
    check(all(os.path.getmtime(p) > t for p, t in train_logs.items()), "a training was kept")
    trained = "".join(open(p).read() for p in train_logs)
    check("resumed" not in trained, "a training resumed a checkpoint made with other settings")
    check(compared(table(out)) == compared(table(reference)),
          f"resumed with new settings:\n{compared(table(out))}\nfresh run:\n{compared(table(reference))}")
    print("changed YAML, then --resume: the changed steps are made again, the table is a fresh run's: ok")


def check_failing_cell(args, w):
    bad = w("no-such-dataset.hdf5")
    config = smoke_variant(args.work, "with-bad-cell", extra=f"""
  - name: broken
    envs: [hopper]
    qualities: [medium]
    dataset: {{source: file, path: {bad}}}
    dims: [1]
    rates: [0.5]
    methods: [mean]
    agents: []
""")
    out = w("failing")
    result = runner(args, "--config", config, "--out", out, expect=1)
    rows = {r["grid"]: r for r in table(out)}
    check(rows["broken"]["status"] == "failed" and "no-such-dataset.hdf5" in rows["broken"]["error"], rows["broken"])
    check(rows["smoke"]["status"] == "done", rows["smoke"])
    check("FAILED" in result.stderr, result.stderr)
    print("a cell with a bad dataset path fails, the others finish: ok")


def check_bad_configs(args, w):
    with open(SMOKE) as f:
        good = f.read()
    cases = [
        ("typo: 1\n", "", "'typo' is not an experiment setting"),
        ("", ("    seeds: [0]", "    seeds: [0]\n    colour: red"), "'grids[0].colour' is not a grid setting"),
        ("", ("envs: [hopper]", "envs: [ant]"), "'grids[0].envs' has 'ant'"),
        ("", ("methods: [oracle, corimp]", "methods: [oracle, magic]"), "'grids[0].methods' has 'magic'"),
        ("", ("rates: [0.5]", "rates: [1.5]"), "'grids[0].rates'"),
        ("", ("dims: [2]", "dims: [3]"), "'grids[0].dims' drops 3 dims of hopper"),
        ("", ("  max_epochs: 3", "  max_epoch: 3"), "'imputer.max_epoch' is not an experiment setting"),
    ]
    for prefix, change, expected in cases:
        text = prefix + (good.replace(change[0], change[1]) if change else good)
        check(not change or change[0] in good, change)
        path = os.path.join(args.work, "bad.yaml")
        with open(path, "w") as f:
            f.write(text)
        out = w("bad-run")
        result = runner(args, "--config", path, "--out", out, expect=1)
        lines = result.stderr.strip().splitlines()
        check(len(lines) == 1 and expected in lines[0], f"expected one line with {expected!r}, got {result.stderr!r}")
        check(not os.path.exists(out), f"a bad config left {out}")
    print(f"{len(cases)} bad configs: one line naming the key, nothing written: ok")


def check_dry_run(args, w):
    out = w("paper")
    paper = os.path.join(ROOT, "config", "experiment_paper.yaml")
    result = runner(args, "--config", paper, "--out", out, "--dry-run")
    # 3 envs x 2 qualities; 2 dims x 5 rates and rate 0.5 x 1..C-1 dims (one shared); 8 methods, 2 agents, 3 seeds:
    # 2304 cells, 2052 trainings. Fig. 2: halfcheetah-medium, 3 dims x 5 rates x 4 methods x TD3+BC x 3 seeds, rate
    # 0.5 the dims grid's: 48 cells more, 36 trainings (its oracle is the dims grid's).
    check("paper: 2352 cells" in result.stdout and "2088 train" in result.stdout,
          f"--dry-run on the paper preset: {result.stdout}")
    check(not os.path.exists(out), "--dry-run wrote the run folder")
    shard = runner(args, "--config", paper, "--out", out, "--dry-run", "--seeds", "1")
    # every grid has seeds 0, 1, 2: a third of the cells
    check("paper: 784 cells" in shard.stdout, f"--dry-run --seeds 1 on the paper preset: {shard.stdout}")
    bad = runner(args, "--config", paper, "--out", out, "--dry-run", "--seeds", "1,9", expect=1)
    check(len(bad.stderr.strip().splitlines()) == 1 and "seed 9 is in no grid" in bad.stderr,
          f"--seeds 1,9: {bad.stderr!r}")
    on_slurm = runner(args, "--config", paper, "--out", out, "--dry-run", "--backend", "slurm", "--background",
                      expect=1)
    check(len(on_slurm.stderr.strip().splitlines()) == 1 and "--background is for the local backend" in on_slurm.stderr,
          f"--background on Slurm: {on_slurm.stderr!r}")
    print("--dry-run on the paper preset: 2352 cells, 2088 trainings, 784 cells of --seeds 1, nothing written: ok")
    # The other long presets, as their headers and the README count them. quick, per seed: fig8 3 envs x 10 methods
    # (oracle, zero, mean, hold_last, interpolate, mice, knn, corimp, corimp_ctx, discard), iql 3 x 4, fig7 3 x 5
    # rates x 8 RMSE-only methods, ros 2 and ros_twin 1: 165 cells, 45 trainings. converged: 4 datasets x 5 methods
    # x 3 seeds: 60 cells, 60 trainings of 300k updates. hopper: 3 dim pairs x 2 rates x 4 methods x 3 seeds, the
    # oracle trained once a seed: 72 cells, 57 trainings.
    for preset, whole, shard in [("quick", "quick: 825 cells", "quick: 165 cells"),
                                 ("converged", "converged: 60 cells", "converged: 20 cells"),
                                 ("hopper", "hopper: 72 cells, 130 steps", "hopper: 24 cells, 44 steps")]:
        path = os.path.join(ROOT, "config", f"experiment_{preset}.yaml")
        every = runner(args, "--config", path, "--out", w(preset), "--dry-run").stdout
        one = runner(args, "--config", path, "--out", w(preset), "--dry-run", "--seeds", "0").stdout
        check(whole in every and shard in one, f"--dry-run on the {preset} preset: {every} / --seeds 0: {one}")
    print("--dry-run on the quick (825 cells, 165 a seed), converged (60, 20) and hopper (72, 24) presets: ok")


def main():
    args = parse_arguments()
    w = path_in(args.work)
    check_bad_configs(args, w)
    check_dry_run(args, w)
    check_smoke_and_rerun(args, w)
    check_failing_cell(args, w)
    config, reference = check_kill_and_resume(args, w)
    check_changed_settings(args, w, config, reference)


if __name__ == "__main__":
    main()
