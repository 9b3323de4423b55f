#!/usr/bin/env python3
"""End to end: train_agent makes a tiny SAC policy, make_dataset rolls it (and random actions) out,
and the files must load in h5py with D4RL's keys, dtypes and episode bookkeeping; the same seed must
give the same arrays and metadata; evaluate_policy and dataset_info report on them; bad input gives one-line errors."""
import json
import pathlib
import subprocess
import sys

import h5py
import numpy as np

from check_lib import Checklist, parse_arguments

D4RL_KEYS = {"observations": np.float32, "actions": np.float32, "rewards": np.float32, "terminals": np.bool_,
             "timeouts": np.bool_, "next_observations": np.float32, "infos/qpos": np.float32,
             "infos/qvel": np.float32}
DIMS = {"hopper": (11, 3, 6, 6), "halfcheetah": (17, 6, 9, 9), "walker2d": (17, 6, 9, 9)}
check = Checklist()


def run(binary, *args, expect_ok=True):
    result = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
    if expect_ok and result.returncode != 0:
        print(result.stdout, result.stderr)
        raise SystemExit(f"{binary.name} failed")
    return result


def check_layout(path, env, rows, cuts=()):
    obs_dim, act_dim, nq, nv = DIMS[env]
    with h5py.File(path, "r") as f:
        for key, dtype in D4RL_KEYS.items():
            check(key in f and f[key].dtype == dtype, f"{path.name}: {key} is {dtype.__name__}")
        check(f["observations"].shape == (rows, obs_dim) and f["next_observations"].shape == (rows, obs_dim),
              f"{path.name}: observations ({rows}, {obs_dim})")
        check(f["actions"].shape == (rows, act_dim), f"{path.name}: actions ({rows}, {act_dim})")
        check(f["rewards"].shape == (rows,), f"{path.name}: rewards ({rows},)")
        check(f["infos/qpos"].shape == (rows, nq) and f["infos/qvel"].shape == (rows, nv),
              f"{path.name}: qpos ({rows}, {nq}), qvel ({rows}, {nv})")
        obs, nxt = f["observations"][:], f["next_observations"][:]
        terminals, timeouts = f["terminals"][:], f["timeouts"][:]
        qpos = f["infos/qpos"][:]
        check(np.abs(f["actions"][:]).max() <= 1.0, f"{path.name}: actions within [-1, 1]")
        check(not np.any(terminals & timeouts), f"{path.name}: no row is both terminal and timeout")
        # qpos is recorded before the step: the observation starts with qpos[1:]
        check(np.array_equal(obs[:, :nq - 1], qpos[:, 1:]), f"{path.name}: observations[:, :nq-1] == qpos[:, 1:]")
        ends = np.flatnonzero(terminals | timeouts)
        check(len(ends) > 0 and ends[-1] == rows - 1, f"{path.name}: the last row ends an episode")
        inside = np.setdiff1d(np.arange(rows - 1), ends)
        check(np.array_equal(nxt[inside], obs[inside + 1]), f"{path.name}: next_observations[i] == observations[i+1] "
                                                            "inside episodes")
        starts = np.concatenate([[0], ends[:-1] + 1])
        lengths = ends - starts + 1
        full = timeouts[ends] & ~np.isin(ends, [rows - 1, *cuts])  # not the cut ends of the parts
        check(np.all(lengths[full] == 1000), f"{path.name}: timeouts exactly at step 1000 ({full.sum()} episodes)")
        check(np.all(lengths <= 1000), f"{path.name}: no episode longer than 1000 steps")
        check(np.all(terminals[ends] | timeouts[ends]), f"{path.name}: episodes end on terminal or timeout")
        return dict(f["metadata"].attrs) if "metadata" in f else {}, lengths, terminals.sum()


def same_content(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = []
        fa.visit(names.append)
        for name in names:
            if isinstance(fa[name], h5py.Dataset) and not np.array_equal(fa[name][:], fb[name][:]):
                return False
        return dict(fa["metadata"].attrs) == dict(fb["metadata"].attrs)


def main():
    args = parse_arguments()
    bin_dir, work = pathlib.Path(args.bin), pathlib.Path(args.work)
    train, make, evaluate, info = (bin_dir / n for n in ("train_agent", "make_dataset", "evaluate_policy",
                                                         "dataset_info"))

    # A tiny policy, trained for a few hundred steps: dataset collection only needs a valid actor.
    run(train, "--algo", "sac", "--env", "hopper", "--steps", 300, "--warmup", 100, "--eval-every", 300,
        "--eval-episodes", 1, "--checkpoint-every", 300, "--sac-hidden", "16,16", "--seed", 1, "--out", work / "run")
    policy = work / "run" / "actor_final.h5"
    check(policy.exists(), "train_agent wrote actor_final.h5")

    # random quality on halfcheetah (never terminates): timeouts every 1000 rows, the cut last episode too
    run(make, "--env", "halfcheetah", "--quality", "random", "--size", 2500, "--seed", 3, work / "random.hdf5")
    metadata, lengths, _ = check_layout(work / "random.hdf5", "halfcheetah", 2500)
    check(list(lengths) == [1000, 1000, 500], f"random halfcheetah episodes {list(lengths)} == [1000, 1000, 500]")
    check(metadata.get("quality") == "random" and metadata.get("algorithm") == "random"
          and metadata.get("seed") == "3" and metadata.get("env") == "halfcheetah", "random metadata")

    # same seed -> same file; another seed -> other data
    run(make, "--env", "halfcheetah", "--quality", "random", "--size", 2500, "--seed", 3, work / "random_again.hdf5")
    run(make, "--env", "halfcheetah", "--quality", "random", "--size", 2500, "--seed", 4, work / "random_other.hdf5")
    check(same_content(work / "random.hdf5", work / "random_again.hdf5"), "same seed: identical arrays and metadata")
    # HDF5 stamps object creation times unless the writer turns track_times off, which it does.
    check((work / "random.hdf5").read_bytes() == (work / "random_again.hdf5").read_bytes(),
          "same seed: byte-identical files")
    check(not same_content(work / "random.hdf5", work / "random_other.hdf5"), "another seed: other data")

    # medium-expert on hopper from the tiny policy (it falls quickly: terminals, short episodes)
    run(make, "--env", "hopper", "--quality", "medium-expert", "--size", 1500, "--seed", 5, "--medium-policy", policy,
        "--expert-policy", policy, "--json", work / "me.json", work / "me.hdf5")
    metadata, lengths, terminals = check_layout(work / "me.hdf5", "hopper", 3000, cuts=[1499])
    check(terminals > 0, f"hopper medium-expert has terminations ({terminals})")
    with h5py.File(work / "me.hdf5", "r") as f:
        check(bool(f["timeouts"][1499] or f["terminals"][1499]), "the medium part ends an episode at row 1499")
    check(metadata.get("medium_policy") == str(policy) and metadata.get("expert_algorithm") == "sac",
          "medium-expert metadata names both policies")
    summary = json.loads((work / "me.json").read_text())
    check(summary["rows"] == 3000 and len(summary["parts"]) == 2, "make_dataset --json summary")

    # evaluate_policy and dataset_info
    result = run(evaluate, "--env", "hopper", "--policy", policy, "--episodes", 3, "--seed", 2, "--json",
                 work / "eval.json")
    evaluation = json.loads((work / "eval.json").read_text())
    check(len(evaluation["returns"]) == 3 and abs(np.mean(evaluation["returns"]) - evaluation["mean_return"]) < 1e-6,
          "evaluate_policy JSON: 3 returns and their mean")
    print("  " + result.stdout.strip())
    result = run(info, work / "me.hdf5", "--json", work / "info.json")
    check("D4RL-normalised episode return (hopper)" in result.stdout, "dataset_info prints the normalised return")
    check("return_normalized_mean" in json.loads((work / "info.json").read_text()), "dataset_info JSON has it too")

    # bad input: one line on stderr naming the problem, non-zero exit, no output file
    bad = [
        ((make, "--env", "ant", "--quality", "random", "--size", 10, work / "bad.hdf5"), "ant"),
        ((make, "--env", "hopper", "--quality", "medium", "--size", 10, "--medium-policy", work / "none.h5",
          work / "bad.hdf5"), "none.h5"),
        ((make, "--env", "walker2d", "--quality", "expert", "--size", 10, "--expert-policy", policy,
          work / "bad.hdf5"), "observation dim 11"),
        ((evaluate, "--env", "walker2d", "--policy", policy), "observation dim 11"),
        ((evaluate, "--env", "hopper", "--policy", work / "random.hdf5"), "random.hdf5"),
        ((train, "--algo", "sac", "--env", "ant", "--steps", 10, "--out", work / "bad_run"), "ant"),
    ]
    for command, expected in bad:
        result = run(*command, expect_ok=False)
        lines = result.stderr.strip().splitlines()
        check(result.returncode != 0 and len(lines) == 1 and expected in lines[0],
              f"{command[0].name} bad input -> {lines[-1] if lines else '(no message)'}")
    check(not (work / "bad.hdf5").exists(), "no output file left by a failed make_dataset")

    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
