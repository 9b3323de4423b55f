#!/usr/bin/env python3
"""bag_to_hdf5 on the real robot bags of ../shared/data/real (config/converter_franka.yaml, converter_ur6dof.yaml):
the exact rows, episodes, recordings and messages of each Franka bag alone, of the five together, and of the
ur6dof bag (nameless JointStates read by index), cross-checked with python rosbag and h5py:
1. the messages on the topic are python rosbag's count;
2. every row is the message the grid point holds (t0 + (k + phase) / rate, the last message at or before it,
   none older than episodes.gap), recomputed here from the header stamps: a Franka row is one message and the
   next (no message held twice), each recording re-anchors its grid, the time between recordings drops nothing;
3. the effort limits are the file's action_low / action_high;
4. the rewardless dataset goes through dataset_info, corrupt_dataset and impute_dataset;
5. on the ur6dof arm, corimp_ctx repairs 2 dims dropped in blocks at rate 0.5 well below interpolation
   (docs/results/real/offline_ur6dof.md: 0.273 against 0.449 at seed 0).
Skipped (exit 77) if the bags are not there."""
import json
import os
import shutil
import sys

import h5py
import numpy as np
import rosbag

from check_lib import argument_parser, check, parse_arguments, path_in, tool

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
FRANKA_TOPIC = "/franka_state_controller/joint_states"
UR_TOPIC = "/joint_state"
# bag -> (messages, rows, episodes): pih_3 loses a message 4.2 s in, which ends an episode and costs two rows
FRANKA = {"franka_panda_gpmpc_pih_1.bag": (394, 392, 1), "franka_panda_gpmpc_pih_2.bag": (291, 289, 1),
          "franka_panda_gpmpc_pih_3.bag": (286, 283, 2), "franka_panda_gpmpc_pih_back_2.bag": (242, 240, 1),
          "franka_panda_gpmpc_pih_back_3.bag": (201, 199, 1)}
UR6DOF = ("ur6dof_gpmpc_acc_twobag_r1.bag", 1348, 1346, 1)


def read_topic(path, topic):
    """stamps (ns), positions, velocities, efforts of a JointState topic, with python rosbag"""
    stamps, fields = [], ([], [], [])
    with rosbag.Bag(path) as bag:
        for _, message, _ in bag.read_messages(topics=[topic]):
            stamps.append(message.header.stamp.to_nsec())
            for values, field in zip(fields, (message.position, message.velocity, message.effort)):
                values.append(list(field))
    return np.array(stamps, dtype=np.int64), *[np.array(values, dtype=np.float64) for values in fields]


def grid_rows(stamps, rate, phase, gap):
    """per episode, the message index each grid point holds (the converter's rule for a single topic)"""
    period = round(1e9 / rate)
    offset = min(round(phase / rate * 1e9), period - 1)
    episodes, current = [], []
    t = stamps[0] + offset
    while t <= stamps[-1]:
        held = np.searchsorted(stamps, t, side="right") - 1
        if t - stamps[held] <= round(gap * 1e9):
            current.append(held)
        elif current:
            episodes.append(current)
            current = []
        t += period
    return [e for e in episodes + [current] if len(e) >= 2]


def convert(args, bags, config, out):
    report = out + ".json"
    tool(args.bin, "bag_to_hdf5", *bags, "-o", out, "--config", config, "--json", report, "--quiet")
    with open(report) as f:
        return json.load(f)


def load(path):
    with h5py.File(path, "r") as f:
        return {key: f[key][()] for key in ["observations", "next_observations", "actions", "action_mask", "rewards",
                                            "terminals", "timeouts"]}, dict(f["metadata"].attrs)


def expected_rows(recordings, rate, phase, gap, observe, act):
    """the rows the bags' messages give, from python rosbag's values: observations, next, actions, timeouts"""
    obs, nxt, actions, timeouts = [], [], [], []
    for stamps, position, velocity, effort in recordings:
        state = observe(position, velocity)
        for held in grid_rows(stamps, rate, phase, gap):
            obs.append(state[held[:-1]])
            nxt.append(state[held[1:]])
            actions.append(act(effort)[held[:-1]])
            timeouts.append(np.arange(len(held) - 1) == len(held) - 2)  # each episode ends with a timeout
    return [np.concatenate(x).astype(np.float32) for x in (obs, nxt, actions)] + [np.concatenate(timeouts)]


def check_dataset(out, report, recordings, messages, rows, episodes, dropped, config):
    data, meta = load(out)
    check(report["messages"] == messages, (out, report["messages"], messages))
    check(report["rows"] == rows and len(data["rewards"]) == rows, (out, report["rows"], rows))
    check(report["episodes"] == episodes and int(meta["episodes"]) == episodes, (out, report["episodes"], episodes))
    check(data["timeouts"].sum() == episodes and data["terminals"].sum() == 0,
          (out, data["timeouts"].sum(), data["terminals"].sum(), episodes))
    check(report["recordings"] == len(recordings) and int(meta["recordings"]) == len(recordings),
          (out, report["recordings"], meta["recordings"], len(recordings)))
    check(report["dropped_samples"] == dropped and int(meta["dropped_samples"]) == dropped, report["dropped_samples"])
    check(report["stale_action_entries"] == 0 and data["action_mask"].all(), (out, report["stale_action_entries"]))
    check(not data["rewards"].any() and meta["reward_source"] == "none", (out, meta["reward_source"]))
    obs, nxt, actions, timeouts = expected_rows(recordings, **config)
    check(len(obs) == rows, (out, len(obs), rows))
    for key, want in [("observations", obs), ("next_observations", nxt), ("actions", actions), ("timeouts", timeouts)]:
        check(np.array_equal(data[key], want), f"{out}: {key} is not the messages'")
    return data, meta


def franka(args, w, real):
    config = os.path.join(ROOT, "config", "converter_franka.yaml")
    grid = dict(rate=29.41176470588235, phase=0.5, gap=0.04, observe=lambda p, v: np.hstack([p, v]), act=lambda e: e)
    recordings = {}
    for name, (messages, rows, episodes) in FRANKA.items():
        bag = os.path.join(real, name)
        recordings[name] = read_topic(bag, FRANKA_TOPIC)
        check(len(recordings[name][0]) == messages, (name, len(recordings[name][0])))
        out = w(name.replace(".bag", ".hdf5"))
        report = convert(args, [bag], config, out)
        data, _ = check_dataset(out, report, [recordings[name]], messages, rows, episodes, episodes - 1, grid)
        # one row per message: no row holds the state of the row before it
        check((np.abs(np.diff(data["observations"], axis=0)).max(axis=1) > 0).all(), name)
        print(f"{name}: {messages} messages -> {rows} rows, {episodes} episode(s)")

    out = w("franka.hdf5")
    bags = [os.path.join(real, name) for name in FRANKA]
    report = convert(args, bags[::-1], config, out)  # the converter orders them by time
    messages, rows, episodes = (sum(v[i] for v in FRANKA.values()) for i in range(3))
    data, meta = check_dataset(out, report, list(recordings.values()), messages, rows, episodes, 1, grid)
    check(meta["action_low"] == "-87,-87,-87,-87,-12,-12,-12", meta["action_low"])
    check(meta["action_high"] == "87,87,87,87,12,12,12", meta["action_high"])
    check(np.all(np.abs(data["actions"]) <= np.array([87, 87, 87, 87, 12, 12, 12])),
          "an action beyond the Franka's effort limits")
    print(f"five Franka bags: {messages} messages -> {rows} rows, {episodes} episodes, {len(FRANKA)} recordings, "
          f"dropped samples {report['dropped_samples']}")
    return out


def ur6dof(args, w, real):
    name, messages, rows, episodes = UR6DOF
    recording = read_topic(os.path.join(real, name), UR_TOPIC)
    check(len(recording[0]) == messages and recording[2].size == 0, "the bag's /joint_state has velocities now?")
    out = w("ur6dof.hdf5")
    report = convert(args, [os.path.join(real, name)], os.path.join(ROOT, "config", "converter_ur6dof.yaml"), out)
    grid = dict(rate=49.5, phase=0.5, gap=0.05, observe=lambda p, v: p, act=lambda e: e)
    data, meta = check_dataset(out, report, [recording], messages, rows, episodes, 0, grid)
    check(meta["joints_by_index"] == "true" and data["observations"].shape[1] == 6,
          (meta["joints_by_index"], data["observations"].shape))
    print(f"{name}: {messages} messages -> {rows} rows, {episodes} episode")
    return out


def repair(args, w, dataset):
    """a dataset without rewards is repaired like any other"""
    for command in [["dataset_info", dataset],
                    ["corrupt_dataset", dataset, w("gappy.hdf5"), "--dims", "2", "--rate", "0.3", "--pattern",
                     "burst", "--seed", "1"],
                    ["impute_dataset", w("gappy.hdf5"), w("repaired.hdf5"), "--method", "mean", "--truth", dataset]]:
        tool(args.bin, *command)
    data, _ = load(w("repaired.hdf5"))
    check(len(data["rewards"]) == sum(v[1] for v in FRANKA.values()) and not data["rewards"].any(),
          len(data["rewards"]))


def repair_ur6dof(args, w, dataset):
    """the cross-joint repair beats the temporal ones on this arm (a regression bound, seed 0 as measured)"""
    tool(args.bin, "corrupt_dataset", dataset, w("ur-gappy.hdf5"), "--dim-list", "0,1", "--rate", "0.5", "--pattern",
         "block", "--seed", "0")
    tool(args.bin, "impute_dataset", w("ur-gappy.hdf5"), w("ur-repaired.hdf5"), "--method",
         "hold_last,interpolate,corimp_ctx", "--context", "state", "--truth", dataset, "--seed", "0", "--json",
         w("ur.json"), "--quiet")
    with open(w("ur.json")) as f:
        rmse = {r["method"]: r["rmse"] for r in json.load(f)["results"]}
    check(rmse["corimp_ctx"] < 0.30 and rmse["corimp_ctx"] < 0.75 * rmse["interpolate"] < rmse["hold_last"], rmse)
    print("ur6dof, dims 0,1 in blocks at 0.5: " + ", ".join(f"{m} {v:.3f}" for m, v in rmse.items()))


def main():
    parser = argument_parser()
    parser.add_argument("--real", default=os.path.join(ROOT, "..", "shared", "data", "real"))
    args = parse_arguments(parser)
    missing = [n for n in [*FRANKA, UR6DOF[0]] if not os.path.exists(os.path.join(args.real, n))]
    if missing:
        print(f"check_real_bags: skipped, {args.real} lacks {', '.join(missing)}")
        sys.exit(77)
    w = path_in(args.work)
    repair(args, w, franka(args, w, args.real))
    repair_ur6dof(args, w, ur6dof(args, w, args.real))
    shutil.rmtree(args.work)
    print("check_real_bags: OK")


if __name__ == "__main__":
    main()
