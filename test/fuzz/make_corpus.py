#!/usr/bin/env python3
"""Writes the fuzz corpus: real files of every kind the parsers read, made by our own tools (datasets,
imputer models, policies), by h5py (a D4RL-style file without our mask), by python rosbag (bags) and
taken from config/ (YAML; the node params also with what the launch files add to them).
Usage: make_corpus.py --bin BUILD/bin --out DIR  ->  DIR/<target>/..."""
import argparse
import json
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


# What the launch files set besides each node config: the params a config leaves to its launch file, so that
# the corpus holds params every node accepts (section None: the whole file is the node's).
LAUNCH_PARAMS = {
    "imputer.yaml": [(None, {"model_file": "/tmp/corimp-fuzz/corimp.h5"})],
    "train.yaml": [("imputer_training", {"data": "/tmp/corimp-fuzz/gappy.hdf5", "method": "corimp",
                                         "model_file": "/tmp/corimp-fuzz/corimp.h5",
                                         "repaired_file": "/tmp/corimp-fuzz/repaired-corimp.hdf5"}),
                   ("agent_training", {"algo": "td3bc", "env": "hopper", "data": "/tmp/corimp-fuzz/repaired.hdf5",
                                       "out_dir": "/tmp/corimp-fuzz/td3bc"})],
    "experiment_node.yaml": [(None, {"config": os.path.join(ROOT, "config", "experiment_smoke.yaml"),
                                     "out_dir": "/tmp/corimp-fuzz/experiment"})],
}


def with_launch_params(text, additions):
    """`text` with each section's params added (JSON strings are YAML scalars), as <param> tags add them."""
    lines = text.splitlines()
    for section, params in additions:
        added = [f"{key}: {json.dumps(value)}" for key, value in params.items()]
        if section is None:
            lines += added
        else:
            at = lines.index(section + ":") + 1
            lines[at:at] = ["  " + line for line in added]
    return "\n".join(lines) + "\n"


def node_params(out):
    for name in ["imputer.yaml", "dropper.yaml", "sim.yaml", "monitor.yaml", "train.yaml", "experiment_node.yaml"]:
        with open(os.path.join(ROOT, "config", name)) as source:
            text = source.read()
        with open(os.path.join(out, "ros_params", name), "w") as target:
            target.write(text)
        if name in LAUNCH_PARAMS:
            with open(os.path.join(out, "ros_params", "launched_" + name), "w") as target:
                target.write(with_launch_params(text, LAUNCH_PARAMS[name]))


def make_corpus(bin_dir, out):
    shutil.rmtree(out, ignore_errors=True)
    work = out + "-work"
    shutil.rmtree(work, ignore_errors=True)
    targets = ["dataset", "model", "policy", "experiment_yaml", "converter_yaml", "bag", "checkpoint", "ros_params"]
    for target in targets:
        os.makedirs(os.path.join(out, target))
    os.makedirs(work)
    data = datasets_and_models(bin_dir, work, out)
    policies_and_checkpoints(bin_dir, data, work, out)
    bags(out)
    yaml_files(out)
    node_params(out)
    shutil.rmtree(work)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    make_corpus(args.bin, args.out)


if __name__ == "__main__":
    main()
