#!/usr/bin/env python3
"""Writes the fuzz corpus: real files of every kind the parsers read, made by our own tools (datasets,
imputer models, policies), by h5py (a D4RL-style file without our mask), by python rosbag (bags) and
taken from config/ (YAML; the node params also with what the launch files add to them); ROS 2 bags (MCAP with and
without a summary, a zstd chunk, sqlite3) and CDR payloads written here, from the same recordings as the bags; a bag
of Float64MultiArray group commands (python rosbag).
Usage: make_corpus.py --bin BUILD/bin --out DIR  ->  DIR/<target>/..."""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import zlib

import genpy
import h5py
import numpy as np
import rosbag
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rosbag2_writer import cdr_joint_state, write_db3  # noqa: E402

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


def cheetah_state(i, t):
    """names, positions and velocities of the halfcheetah joint state at step i (time t) every recording here sends"""
    names = ["rootx", "rootz", "rooty"] + CHEETAH_JOINTS
    return names, [0.01 * i] + [np.sin(t + j) for j in range(8)], [np.cos(t + j) for j in range(9)]


def bags(out):
    """Halfcheetah joint states and effort commands at 100 Hz, as sim_node publishes them."""
    for name, seconds, drop_every in [("clean.bag", 2.0, 0), ("dropouts.bag", 1.5, 7)]:
        with rosbag.Bag(os.path.join(out, "bag", name), "w", chunk_threshold=4096) as bag:
            for i in range(int(seconds * 100)):
                t = 1.0 + i * 0.01
                state = JointState()
                state.header.stamp = stamp(t)
                state.name, state.position, state.velocity = cheetah_state(i, t)
                state.effort = [0.0] * 9
                bag.write("/joint_states", state, stamp(t))
                for j, joint in enumerate(CHEETAH_JOINTS):
                    if drop_every and (i + j) % drop_every == 0:
                        continue
                    bag.write(f"/sim/{joint}_effort_controller/command", Float64(np.sin(2 * t + j)), stamp(t + 0.001))


def group_bags(out):
    """The same joint states with the efforts as one Float64MultiArray group command per step: in joint order, with a
    NaN, shorter, or labelled (one size-1 dimension per value, some joints left out) as the dropper sends them."""
    with rosbag.Bag(os.path.join(out, "group_bag", "group.bag"), "w", chunk_threshold=4096) as bag:
        for i in range(150):
            t = 1.0 + i * 0.01
            state = JointState()
            state.header.stamp = stamp(t)
            state.name, state.position, state.velocity = cheetah_state(i, t)
            bag.write("/joint_states", state, stamp(t))
            efforts = [np.sin(2 * t + j) for j in range(6)]
            command = Float64MultiArray()
            if i % 7 == 3:
                efforts[i % 6] = float("nan")
            if i % 11 == 5:
                efforts = efforts[:4]
            if i % 5 == 2:
                kept = [j for j in range(6) if (i + j) % 3]
                command.layout.dim = [MultiArrayDimension(CHEETAH_JOINTS[j], 1, 1) for j in kept]
                efforts = [efforts[j] for j in kept if j < len(efforts)]
                command.layout.dim = command.layout.dim[:len(efforts)]
            command.data = efforts
            bag.write("/effort_controller/command", command, stamp(t + 0.001))


def recording(seconds, drop_every):
    """(topic, type, time ns, CDR payload) of the halfcheetah recording bags() writes, in time order"""
    messages = []
    for i in range(int(seconds * 100)):
        t = 1.0 + i * 0.01
        ns = int(round(t * 1e9))
        names, position, velocity = cheetah_state(i, t)
        messages.append(("/joint_states", "sensor_msgs/msg/JointState", ns,
                         cdr_joint_state(ns // 10**9, ns % 10**9, names, position, velocity, [0.0] * 9)))
        for j, joint in enumerate(CHEETAH_JOINTS):
            if not (drop_every and (i + j) % drop_every == 0):
                messages.append((f"/sim/{joint}_effort_controller/command", "std_msgs/msg/Float64", ns + 10**6,
                                 b"\x00\x01\x00\x00" + struct.pack("<d", np.sin(2 * t + j))))
    return sorted(messages, key=lambda m: m[2])


def mcap_record(op, content):
    return bytes([op]) + struct.pack("<Q", len(content)) + content


def mcap_string(value):
    return struct.pack("<I", len(value)) + value.encode()


def write_mcap(path, messages, summary=True, compression=""):
    """one chunk of every Schema, Channel and Message record (foxglove/mcap spec), then the summary's Schema,
    Channel and Chunk Index records, or none (a reader must scan)"""
    topics = sorted({(topic, msgtype) for topic, msgtype, _, _ in messages})
    schemas = {msgtype: i + 1 for i, msgtype in enumerate(sorted({t for _, t in topics}))}
    channels = {topic: i for i, (topic, _) in enumerate(topics)}
    definitions = b""
    for msgtype, id_ in schemas.items():
        definitions += mcap_record(0x03, struct.pack("<H", id_) + mcap_string(msgtype) + mcap_string("ros2msg") +
                                   struct.pack("<I", 0))
    for topic, msgtype in topics:
        definitions += mcap_record(0x04, struct.pack("<HH", channels[topic], schemas[msgtype]) + mcap_string(topic) +
                                   mcap_string("cdr") + struct.pack("<I", 0))
    records = definitions + b"".join(
        mcap_record(0x05, struct.pack("<HIQQ", channels[topic], n, ns, ns) + data)
        for n, (topic, _, ns, data) in enumerate(messages))
    stored = records if compression == "" else subprocess.run(["zstd", "-c"], input=records, capture_output=True,
                                                              check=True).stdout
    start, end = messages[0][2], messages[-1][2]
    header = mcap_record(0x01, mcap_string("ros2") + mcap_string("corimp make_corpus.py"))
    chunk_at = 8 + len(header)
    chunk = mcap_record(0x06, struct.pack("<QQQI", start, end, len(records), zlib.crc32(records)) +
                        mcap_string(compression) + struct.pack("<Q", len(stored)) + stored)
    data = b"\x89MCAP0\r\n" + header + chunk + mcap_record(0x0F, struct.pack("<I", 0))
    summary_start = 0
    if summary:
        summary_start = len(data)
        index = mcap_record(0x08, struct.pack("<QQQQ", start, end, chunk_at, len(chunk)) + struct.pack("<I", 0) +
                            struct.pack("<Q", 0) + mcap_string(compression) + struct.pack("<QQ", len(stored),
                                                                                          len(records)))
        data += definitions + index
    data += mcap_record(0x02, struct.pack("<QQI", summary_start, 0, 0)) + b"\x89MCAP0\r\n"
    with open(path, "wb") as f:
        f.write(data)


def ros2_bags(out):
    """the recordings of bags() as ROS 2 bags, and their payloads alone"""
    clean, dropouts = recording(1.0, 0), recording(0.5, 7)
    write_mcap(os.path.join(out, "mcap", "clean.mcap"), clean)
    write_mcap(os.path.join(out, "mcap", "dropouts_zstd.mcap"), dropouts, compression="zstd")
    write_mcap(os.path.join(out, "mcap", "no_summary.mcap"), dropouts, summary=False)
    write_db3(os.path.join(out, "db3", "clean.db3"), clean)
    write_db3(os.path.join(out, "db3", "dropouts.db3"), dropouts)
    for name, data in [("joint_state.cdr", clean[0][3]), ("float64.cdr", clean[1][3]),
                       ("bool.cdr", b"\x00\x01\x00\x00\x01"),
                       ("float64_multi_array.cdr", b"\x00\x01\x00\x00" + struct.pack("<I", 1) +
                        struct.pack("<I", 2) + b"x\x00" + b"\x00\x00" + struct.pack("<III", 3, 3, 0) +
                        struct.pack("<I", 3) + b"\x00" * 4 + struct.pack("<3d", 1.5, -2.0, 3.25))]:
        with open(os.path.join(out, "cdr", name), "wb") as f:
            f.write(data)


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
    # a folder per target fuzz_parsers has (fuzz_targets.cpp's table): the writers below fill them
    targets = subprocess.run([os.path.join(bin_dir, "fuzz_parsers"), "list"], check=True, capture_output=True,
                             text=True).stdout.split()
    for target in targets:
        os.makedirs(os.path.join(out, target))
    os.makedirs(work)
    data = datasets_and_models(bin_dir, work, out)
    policies_and_checkpoints(bin_dir, data, work, out)
    bags(out)
    group_bags(out)
    ros2_bags(out)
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
