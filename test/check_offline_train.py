#!/usr/bin/env python3
"""train_agent --algo td3bc|iql end to end on small hopper-shaped files: the run writes its curve,
summary (final score = mean of the last five evaluations) and a final actor that evaluate_policy (which
must be built) scores exactly as the run's last evaluation did; --resume continues from the checkpoint
(IQL only with the --steps its cosine schedule was made for); the discard baseline drops incomplete
rows. Bad input — dims that do not match the env, an empty dataset, NaN rewards, nothing left after
discarding, a flag's value its setting's rule refuses — gives one clear line on stderr and a non-zero exit."""
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time

import h5py
import numpy as np

import check_lib
from check_lib import CheckFailed, check, parse_arguments, path_in, tool

OBS, ACT = 11, 3  # hopper


def write(path, n=600, obs_dim=OBS, act_dim=ACT, nan_reward=False, all_incomplete=False, episode=100):
    rng = np.random.default_rng(1)
    obs = rng.standard_normal((n, obs_dim)).astype(np.float32)
    rewards = rng.standard_normal(n).astype(np.float32)
    if nan_reward:
        rewards[5] = np.nan
    timeouts = np.zeros(n, bool)
    timeouts[episode - 1::episode] = True
    with h5py.File(path, "w") as f:
        f["observations"] = obs
        f["actions"] = rng.uniform(-1, 1, (n, act_dim)).astype(np.float32)
        f["rewards"] = rewards
        f["terminals"] = np.zeros(n, bool)
        f["timeouts"] = timeouts
        f["next_observations"] = np.roll(obs, -1, axis=0)
        mask = np.ones((n, act_dim), np.uint8)
        mask[::3, 1] = 0
        if all_incomplete:
            mask[:, 0] = 0
        f["action_mask"] = mask
    return path


def run(args, *command, expect_ok=True):
    return tool(args.bin, *command, expect=0 if expect_ok else None)


def expect_failure(args, fragment, *command):
    line = check_lib.expect_failure(args.bin, fragment, *command)
    print(f"ok   {command[2]} {os.path.basename(command[4])}: {line}")


def train(args, algo, data, out, steps, *extra, expect_ok=True):
    return run(args, "train_agent", "--algo", algo, "--data", data, "--env", "hopper", "--steps", str(steps),
               "--eval-every", "25", "--eval-episodes", "2", "--checkpoint-every", "25", "--seed", "3", "--out", out,
               *extra, expect_ok=expect_ok)


def main():
    args = parse_arguments()
    w = path_in(args.work)

    data = write(w("hopper.hdf5"))
    for algo, extra in (("td3bc", []), ("iql", ["--iql-deterministic"])):
        out = w(f"run_{algo}")
        train(args, algo, data, out, 100, *extra)
        with open(os.path.join(out, "curve.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        check([int(float(r["step"])) for r in rows] == [25, 50, 75, 100], rows)
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        last_five = [float(r["eval_normalized_mean"]) for r in rows][-5:]
        check(abs(summary["final_score"] - sum(last_five) / len(last_five)) < 1e-6, summary)
        check(summary["algorithm"] == algo and summary["steps"] == 100, summary)
        check(summary["dataset"]["transitions"] == 600 - 6, summary)  # the six timeouts are dropped
        if algo == "iql":
            # the actor's cosine schedule was made for 100 steps: stretching it mid-run is refused
            refused = train(args, algo, data, out, 125, *extra, "--resume", expect_ok=False)
            errors = [line for line in refused.stderr.splitlines() if "error" in line]
            check(refused.returncode != 0 and len(errors) == 1, refused.stderr)
            check("schedule spans 100 steps, this run asks for 125" in errors[0], errors)
            resumed_to = "resume to 125 refused (cosine schedule of 100)"
        else:
            resumed = train(args, algo, data, out, 125, *extra, "--resume")
            check("resumed" in resumed.stderr, resumed.stderr)
            with open(os.path.join(out, "curve.csv"), newline="") as f:
                steps = [int(float(r["step"])) for r in csv.DictReader(f)]
            check(steps == [25, 50, 75, 100, 125], steps)
            resumed_to = "resumed to 125"
        actor = os.path.join(out, "actor_final.h5")
        with h5py.File(actor, "r") as f:
            check(f.attrs["policy_class"] in (b"deterministic_tanh", "deterministic_tanh"), dict(f.attrs))
            check(f["state_mean"].shape == (1, OBS), list(f))
        # evaluate_policy on the final actor, with the run's seed and episodes, is the run's last evaluation
        # (which the curve keeps to 6 significant digits)
        with open(os.path.join(out, "curve.json")) as f:
            last = json.load(f)["rows"][-1]
        run(args, "evaluate_policy", "--policy", actor, "--env", "hopper", "--episodes", "2", "--seed", "3",
            "--json", os.path.join(out, "evaluated.json"))
        with open(os.path.join(out, "evaluated.json")) as f:
            scored = json.load(f)
        check(scored["episodes"] == 2 and len(scored["returns"]) == 2, scored)
        check(abs(scored["mean_return"] - sum(scored["returns"]) / 2) < 1e-9, scored)
        for mine, logged in (("mean_return", "eval_return_mean"), ("mean_normalized", "eval_normalized_mean")):
            check(abs(scored[mine] - last[logged]) <= 1e-5 * max(1.0, abs(last[logged])), (mine, scored, last))
        print(f"ok   {algo}: 100 steps, {resumed_to}, final score {summary['final_score']:.2f}; evaluate_policy "
              f"on actor_final gives the run's last evaluation, return {scored['mean_return']:.3f}")

    # Ctrl-C: stops between two updates with a checkpoint, exit 0; --resume continues from that step
    out = w("run_interrupted")
    command = [os.path.join(args.bin, "train_agent"), "--algo", "td3bc", "--data", data, "--env", "hopper",
               "--steps", "100000000", "--eval-every", "1000000", "--checkpoint-every", "1000000", "--out", out]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stderr_lines, started = [], threading.Event()

    def read_stderr():
        for line in process.stderr:
            stderr_lines.append(line)
            if line.rstrip().endswith("starting"):  # the loop's first progress line, before step 1
                started.set()
        started.set()  # the run ended without starting: the exit code below says why

    reader = threading.Thread(target=read_stderr)
    reader.start()
    if not started.wait(timeout=60):
        process.kill()
        reader.join()
        raise CheckFailed(f"interrupted train_agent: no 'starting' line in 60 s\n{''.join(stderr_lines)}")
    time.sleep(1.0)  # some updates, so the stop comes between two of them
    process.send_signal(signal.SIGINT)
    process.wait(timeout=60)
    reader.join()
    stdout, stderr = process.stdout.read(), "".join(stderr_lines)
    check(process.returncode == 0, f"interrupted train_agent: exit {process.returncode}\n{stdout}\n{stderr}")
    check("stopped at step" in stdout, stdout)
    stopped_at = int(stdout.split("stopped at step ")[1].split()[0].rstrip(","))
    check(stopped_at > 0 and os.path.exists(os.path.join(out, "checkpoint.h5")), stdout)
    resumed = run(args, "train_agent", "--algo", "td3bc", "--data", data, "--env", "hopper", "--steps",
                  str(stopped_at + 10), "--eval-every", "1000000", "--eval-episodes", "1", "--out", out, "--resume")
    check(f"at step {stopped_at}" in resumed.stderr, resumed.stderr)
    print(f"ok   SIGINT: stopped at step {stopped_at} with a checkpoint; --resume continued to {stopped_at + 10}")

    train(args, "td3bc", data, w("run_discard"), 25, "--drop-incomplete-actions")
    with open(os.path.join(w("run_discard"), "summary.json")) as f:
        summary = json.load(f)
    check(summary["dataset"]["rows_incomplete_dropped"] == 200, summary)  # every third row lacks action 1
    print(f"ok   --drop-incomplete-actions: {summary['dataset']['rows_incomplete_dropped']} rows dropped")

    cheetah = write(w("cheetah_shaped.hdf5"), obs_dim=17, act_dim=6)
    expect_failure(args, "observations x actions are 17 x 6 wide, env hopper has 11 x 3",
                   "train_agent", "--algo", "td3bc", "--data", cheetah, "--env", "hopper", "--steps", "10",
                   "--out", w("bad1"))
    empty = write(w("empty.hdf5"), n=0)
    expect_failure(args, "empty.hdf5", "train_agent", "--algo", "iql", "--data", empty, "--env", "hopper",
                   "--steps", "10", "--out", w("bad2"))
    nan = write(w("nan_rewards.hdf5"), nan_reward=True)
    expect_failure(args, "'rewards' holds NaN or inf at row 5", "train_agent", "--algo", "td3bc", "--data", nan,
                   "--env", "hopper", "--steps", "10", "--out", w("bad3"))
    incomplete = write(w("all_incomplete.hdf5"), all_incomplete=True)
    expect_failure(args, "no rows left to train on", "train_agent", "--algo", "td3bc", "--data", incomplete,
                   "--env", "hopper", "--steps", "10", "--out", w("bad4"), "--drop-incomplete-actions")
    expect_failure(args, "missing.hdf5", "train_agent", "--algo", "iql", "--data", w("missing.hdf5"), "--env", "hopper",
                   "--steps", "10", "--out", w("bad5"))
    expect_failure(args, "--sac-hidden: expected comma-separated positive layer widths, got '256,x'", "train_agent",
                   "--algo", "sac", "--env", "hopper", "--steps", "10", "--out", w("bad6"), "--sac-hidden", "256,x")
    # A value its setting's rule refuses (the table's, rl/agent_training.h) is one line naming the param, the flag and
    # the rule, exit 1, and no run folder: it is refused before any training, the dataset not even read.
    for algo, flags, fragment in [
            ("td3bc", ["--steps", "-5"], "steps (--steps) must be positive, got -5"),
            ("td3bc", ["--steps", "10", "--td3bc-batch", "0"], "td3bc_batch (--td3bc-batch) must be positive, got 0"),
            ("td3bc", ["--steps", "10", "--td3bc-alpha", "nan"],
             "td3bc_alpha (--td3bc-alpha) must be a finite number, not negative, got nan"),
            ("td3bc", ["--steps", "10", "--td3bc-discount", "1.5"],
             "td3bc_discount (--td3bc-discount) must be a number in [0, 1], got 1.5"),
            ("iql", ["--steps", "10", "--iql-expectile", "-0.5"],
             "iql_expectile (--iql-expectile) must be a number in [0, 1], got -0.5"),
    ]:
        out = w("bad_value")
        command = ["train_agent", "--algo", algo, "--data", data, "--env", "hopper", "--out", out, *flags]
        line = check_lib.refusal(tool(args.bin, *command, expect=1), fragment, " ".join(command))
        check(line == "train_agent: error: " + fragment, line)
        check(not os.path.exists(out), f"{' '.join(command)}: made {out}")
        print(f"ok   {algo} {' '.join(flags)}: {line}")
    print("all offline train_agent checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
