#!/usr/bin/env python3
"""Bags written by python rosbag, converted by bag_to_hdf5 and read back with h5py:
1. a hand-computed case (linear interpolation on header stamps that arrive in a burst, ZOH on record time);
2. a longer stream with jitter, command dropouts, a NaN command and a joint-state gap, split over two
   bags given in the wrong order: bit-identical to bench/peer_bag_to_hdf5.py (python rosbag + h5py);
3. bad input through the CLI: one line on stderr naming the problem, non-zero exit, nothing left behind."""
import os
import shutil
import subprocess
import sys

import genpy
import h5py
import numpy as np
import rosbag
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

import check_lib
from check_lib import check, parse_arguments, path_in, tool

HERE = os.path.dirname(os.path.abspath(__file__))
PEER = os.path.join(HERE, "..", "bench", "peer_bag_to_hdf5.py")
KEYS = ["observations", "next_observations", "actions", "action_mask", "rewards", "terminals", "timeouts",
        "infos/qpos", "infos/qvel"]


def ns(t_ns):
    return genpy.Time(int(t_ns // 10**9), int(t_ns % 10**9))


def joint_state(stamp_ns, names, position, velocity):
    message = JointState()
    message.header.stamp = ns(stamp_ns)
    message.name, message.position, message.velocity = names, list(position), list(velocity)
    return message


def float64(value):
    message = Float64()
    message.data = value
    return message


def config(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def run(args, *command):
    return tool(args.bin, "bag_to_hdf5", *command, expect=None)


def load(path):
    with h5py.File(path, "r") as f:
        return {key: f[key][()] for key in KEYS}, dict(f["metadata"].attrs) if "metadata" in f else {}


def hand_computed(args, w):
    bag_path = w("burst.bag")
    with rosbag.Bag(bag_path, "w") as bag:
        # stamps 1.0 1.1 1.2 s, recorded at 1.00 1.15 1.20 s; positions 0 1 2
        for i, record in enumerate([1_000_000_000, 1_150_000_000, 1_200_000_000]):
            bag.write("/joint_states", joint_state(1_000_000_000 + i * 100_000_000, ["j"], [float(i)], [0.0]), ns(record))
        for i in range(5):
            bag.write("/j/command", float64(0.5 * i), ns(1_000_000_000 + i * 50_000_000))
    base = "joints: [j]\nrate: 20\nstale_after: 0.1\n"
    out = w("burst.hdf5")
    result = run(args, bag_path, "-o", out, "--config", config(w("linear.yaml"), base + "interpolation: linear\n"))
    check(result.returncode == 0, result.stderr)
    data, meta = load(out)
    # samples 1.0 1.05 1.1 1.15 1.2 -> positions 0 .5 1 1.5 2 (stamps), commands 0 .5 1 1.5 (record time)
    check(np.array_equal(data["observations"][:, 0], [0, 0.5, 1, 1.5]), data["observations"])
    check(np.array_equal(data["next_observations"][:, 0], [0.5, 1, 1.5, 2]), data["next_observations"])
    check(np.array_equal(data["actions"][:, 0], [0, 0.5, 1, 1.5]), data["actions"])
    check(np.array_equal(data["timeouts"], [0, 0, 0, 1]), data["timeouts"])
    check(meta["interpolation"] == "linear" and meta["time_source"].startswith("header"), meta)

    result = run(args, bag_path, "-o", out, "--config", config(w("record.yaml"), base + "time_source: record\n"))
    check(result.returncode == 0, result.stderr)
    data, meta = load(out)
    # record time, ZOH: the message stamped 1.1 arrives at 1.15
    check(np.array_equal(data["observations"][:, 0], [0, 0, 0, 1]), data["observations"])
    check(np.array_equal(data["next_observations"][:, 0], [0, 0, 1, 2]), data["next_observations"])
    check(meta["time_source"] == "record", meta)


def stream_bags(w):
    """20 s of 3 joints at ~100 Hz with jitter, commands with dropouts, a NaN and a 1 s gap; two bags."""
    rng = np.random.default_rng(7)
    joints = ["hip", "knee", "ankle"]
    events = []
    t = 5_000_000_000
    while t < 25_000_000_000:
        if not 12_000_000_000 < t < 13_000_000_000:  # the joint-state gap
            q = rng.standard_normal(3)
            events.append((t + int(rng.integers(0, 2_000_000)), "/joint_states",
                           joint_state(t, joints, q, rng.standard_normal(3))))
        for j, joint in enumerate(joints):
            dropped = (j == 1 and 8_000_000_000 < t < 8_300_000_000) or (j == 2 and rng.random() < 0.05)
            if not dropped:
                value = float("nan") if (j == 0 and t == 9_000_000_000) else float(rng.uniform(-1, 1))
                events.append((t + int(rng.integers(0, 9_000_000)), f"/{joint}/command", float64(value)))
        t += 10_000_000
    events.sort(key=lambda e: e[0])
    paths = [w("stream_a.bag"), w("stream_b.bag")]
    with rosbag.Bag(paths[0], "w") as first, rosbag.Bag(paths[1], "w") as second:
        for i, (record, topic, message) in enumerate(events):
            (first if record < 15_000_000_000 else second).write(topic, message, ns(record))
    return joints, paths[::-1]


def matches_python_peer(args, w):
    joints, bags = stream_bags(w)
    ours, theirs = w("ours.hdf5"), w("theirs.hdf5")
    cfg = config(w("stream.yaml"), f"joints: [{', '.join(joints)}]\nrate: 50\ntime_source: record\n"
                                   "stale_after: 0.03\nepisodes: {gap: 0.1}\n")
    result = run(args, *bags, "-o", ours, "--config", cfg, "--quiet")
    check(result.returncode == 0, result.stderr)
    peer = subprocess.run([sys.executable, PEER, *bags, "-o", theirs, "--joints", ",".join(joints), "--rate", "50",
                           "--stale-after", "0.03", "--gap", "0.1"], capture_output=True, text=True)
    check(peer.returncode == 0, peer.stderr)
    a, meta = load(ours)
    b, _ = load(theirs)
    for key in KEYS:
        check(a[key].shape == b[key].shape, f"{key}: {a[key].shape} vs {b[key].shape}")
        check(np.array_equal(a[key].astype(np.float64), b[key].astype(np.float64)), f"{key} differs")
    n = len(a["rewards"])
    check(900 < n < 1000, n)  # 20 s at 50 Hz less the gap
    check(a["timeouts"].sum() == 2, f"{a['timeouts'].sum()} timeouts, expected 2")  # the gap and the end
    missing = (a["action_mask"] == 0).sum(axis=0)
    check(missing[0] >= 1 and missing[1] >= 10 and missing[2] > 0, missing)
    check(int(meta["stale_action_entries"]) == missing.sum(), (meta["stale_action_entries"], missing))
    check(meta["bags"] == "stream_b.bag,stream_a.bag", meta["bags"])
    print(f"python peer agrees on {n} rows; missing per joint {missing.tolist()}")
    return bags, cfg


def expect_failure(args, fragment, *command):
    """bag_to_hdf5 refuses in one line and leaves nothing named as its -o output"""
    check_lib.expect_failure(args.bin, fragment, "bag_to_hdf5", *command, output=command[command.index("-o") + 1])


def bad_input(args, w, bags, cfg):
    result = run(args, "--help")
    check(result.returncode == 0 and "Usage" in result.stdout,
          f"bag_to_hdf5 --help: exit {result.returncode}\n{result.stdout}")
    out = w("bad.hdf5")
    good = bags[1]
    expect_failure(args, "absent.bag: no such bag file", w("absent.bag"), "-o", out, "--config", cfg)

    unindexed = w("unindexed.bag")
    shutil.copy(good, unindexed)
    with open(unindexed, "r+b") as f:
        head = f.read(4096)
        f.seek(head.index(b"index_pos=") + 10)
        f.write(b"\0" * 8)
    expect_failure(args, f"not indexed (a recording that was not closed?); run 'rosbag reindex {unindexed}'",
                   unindexed, "-o", out, "--config", cfg)

    truncated = w("truncated.bag")
    with open(good, "rb") as f, open(truncated, "wb") as g:
        g.write(f.read(os.path.getsize(good) // 2))
    expect_failure(args, "rosbag reindex", truncated, "-o", out, "--config", cfg)

    expect_failure(args, "topic '/toe/command' (std_msgs/Float64) is not in the bag", good, "-o", out, "--config",
                   config(w("toe.yaml"), "joints: [hip, knee, ankle, toe]\ntime_source: record\n"))

    typed = w("typed.bag")
    with rosbag.Bag(typed, "w") as bag:
        bag.write("/joint_states", float64(1.0), ns(1_000_000_000))
        bag.write("/hip/command", joint_state(1_000_000_000, ["hip"], [0.0], [0.0]), ns(1_000_000_000))
    expect_failure(args, "topic '/hip/command' is sensor_msgs/JointState, expected std_msgs/Float64", typed, "-o",
                   out, "--config", config(w("hip.yaml"), "joints: [hip]\nobservations: {joint_states_topic: /hip_states}\n"
                                                           "actions: {topics: [/hip/command]}\n"))

    unordered = w("unordered.bag")
    with rosbag.Bag(unordered, "w") as bag:
        bag.write("/joint_states", joint_state(2_000_000_000, ["hip"], [0.0], [0.0]), ns(2_000_000_000))
        bag.write("/joint_states", joint_state(1_500_000_000, ["hip"], [0.0], [0.0]), ns(2_100_000_000))
        bag.write("/hip/command", float64(0.0), ns(2_000_000_000))
    expect_failure(args, "topic '/joint_states': header stamps out of order (1.500000 s after 2.000000 s", unordered,
                   "-o", out, "--config", config(w("hip2.yaml"), "joints: [hip]\n"))

    expect_failure(args, "no messages on the configured topics in the time window", good, "-o", out, "--config",
                   config(w("window.yaml"), "joints: [hip, knee, ankle]\nwindow: {start: 1000, duration: 1}\n"))
    expect_failure(args, "'episodes.gapp' is not a converter setting", good, "-o", out, "--config",
                   config(w("typo.yaml"), "joints: [hip]\nepisodes: {gapp: 1}\n"))
    expect_failure(args, "'rate' must be positive", good, "-o", out, "--config",
                   config(w("rate.yaml"), "joints: [hip]\nrate: 0\n"))


def main():
    args = parse_arguments()
    w = path_in(args.work)
    hand_computed(args, w)
    bags, cfg = matches_python_peer(args, w)
    bad_input(args, w, bags, cfg)
    shutil.rmtree(args.work)
    print("check_bag_python: OK")


if __name__ == "__main__":
    main()
