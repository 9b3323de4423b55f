#!/usr/bin/env python3
"""Writes the fuzz corpus: real files of every kind the parsers read, made by our own tools (datasets,
imputer models, policies), by h5py (a D4RL-style file without our mask), by python rosbag (bags) and
taken from config/ (YAML). Usage: make_corpus.py --bin BUILD/bin --out DIR  ->  DIR/<target>/..."""
import argparse
import os
import shutil
import subprocess

import genpy
import h5py
import numpy as np
import rosbag
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHEETAH_JOINTS = ["bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"]


def tool(bin_dir, name, *args):
    subprocess.run([os.path.join(bin_dir, name), *map(str, args)], check=True, capture_output=True, timeout=300)


def datasets_and_models(bin_dir, work, out):
    data = os.path.join(work, "hopper.h5")
    tool(bin_dir, "make_dataset", "--env", "hopper", "--quality", "medium", "--size", 300, "--seed", 0,
         "--policies", os.path.join(ROOT, "policies"), data)
    corrupted = os.path.join(out, "dataset", "corrupted.h5")
    tool(bin_dir, "corrupt_dataset", data, corrupted, "--dims", 2, "--rate", 0.5, "--seed", 0)
    models = os.path.join(out, "model")
    tool(bin_dir, "impute_dataset", corrupted, os.path.join(work, "repaired.h5"), "--method",
         "zero,mean,mice,knn,corimp,corimp_ctx", "--hidden", 16, "--max-epochs", 2, "--model-dir", models, "--quiet")
    shutil.copy(data, os.path.join(out, "dataset", "complete.h5"))
    shutil.copy(os.path.join(work, "repaired-corimp.h5"), os.path.join(out, "dataset", "repaired.h5"))
    # D4RL's own layout: no action_mask, no next_observations, NaN for the missing actions (--missing-as nan).
    with h5py.File(data, "r") as source, h5py.File(os.path.join(out, "dataset", "d4rl_nan.h5"), "w") as target:
        for key in ["observations", "rewards", "terminals", "timeouts"]:
            target[key] = source[key][:100]
        actions = source["actions"][:100].copy()
        actions[::3, 1] = np.nan
        target["actions"] = actions
    return data


def policies_and_checkpoints(bin_dir, data, work, out):
    shutil.copy(os.path.join(ROOT, "policies", "hopper-medium.h5"), os.path.join(out, "policy", "sac.h5"))
    for algo in ["td3bc", "iql", "sac"]:
        run = os.path.join(work, algo)
        # 300 rows are one episode: IQL's reward scale (by the spread of episode returns) needs two
        source = {"sac": ["--warmup", 20], "iql": ["--data", data, "--iql-no-reward-scale"]}.get(algo, ["--data", data])
        tool(bin_dir, "train_agent", "--algo", algo, *source, "--env", "hopper", "--steps", 40, "--eval-every", 20,
             "--eval-episodes", 1, "--checkpoint-every", 20, "--seed", 0, "--out", run)
        shutil.copy(os.path.join(run, "checkpoint.h5"), os.path.join(out, "checkpoint", algo + ".h5"))
        if algo != "sac":
            shutil.copy(os.path.join(run, "actor_final.h5"), os.path.join(out, "policy", algo + ".h5"))


def stamp(seconds):
    return genpy.Time.from_sec(seconds)


def bags(out):
    """Halfcheetah joint states and effort commands at 100 Hz, as sim_node publishes them."""
    for name, seconds, drop_every in [("clean.bag", 2.0, 0), ("dropouts.bag", 1.5, 7)]:
        with rosbag.Bag(os.path.join(out, "bag", name), "w", chunk_threshold=4096) as bag:
            for i in range(int(seconds * 100)):
                t = 1.0 + i * 0.01
                state = JointState()
                state.header.stamp = stamp(t)
                state.name = ["rootx", "rootz", "rooty"] + CHEETAH_JOINTS
                state.position = [0.01 * i] + [np.sin(t + j) for j in range(8)]
                state.velocity = [np.cos(t + j) for j in range(9)]
                state.effort = [0.0] * 9
                bag.write("/joint_states", state, stamp(t))
                for j, joint in enumerate(CHEETAH_JOINTS):
                    if drop_every and (i + j) % drop_every == 0:
                        continue
                    bag.write(f"/sim/{joint}_effort_controller/command", Float64(np.sin(2 * t + j)), stamp(t + 0.001))


def yaml_files(out):
    for name in sorted(os.listdir(os.path.join(ROOT, "config"))):
        if name.startswith("experiment_") and name != "experiment_node.yaml":  # that one holds node params
            shutil.copy(os.path.join(ROOT, "config", name), os.path.join(out, "experiment_yaml", name))
        if name.startswith("converter"):
            shutil.copy(os.path.join(ROOT, "config", name), os.path.join(out, "converter_yaml", name))


def make_corpus(bin_dir, out):
    shutil.rmtree(out, ignore_errors=True)
    work = out + "-work"
    shutil.rmtree(work, ignore_errors=True)
    for target in ["dataset", "model", "policy", "experiment_yaml", "converter_yaml", "bag", "checkpoint"]:
        os.makedirs(os.path.join(out, target))
    os.makedirs(work)
    data = datasets_and_models(bin_dir, work, out)
    policies_and_checkpoints(bin_dir, data, work, out)
    bags(out)
    yaml_files(out)
    shutil.rmtree(work)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    make_corpus(args.bin, args.out)


if __name__ == "__main__":
    main()
