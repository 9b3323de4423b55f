#!/usr/bin/env python3
"""A dataset that came through ROS is the env's own: scripts/record_sim_dataset.py records sim_node (the committed
hopper-medium policy, sampled actions) with rosbag record and converts the bag with bag_to_hdf5; every episode it
keeps must be, array for array and bit for bit, the episode of make_dataset with the same seed that starts in the
same state (sim_node seeds resets and policy noise as make_dataset does). That covers the observations (qpos
without root x, clipped qvel), the actions (efforts / gear), the env's rewards, terminals at falls, timeouts at
1000 steps, next_observations at episode ends (each episode's final state) and infos/qpos, infos/qvel. The same
messages in a ROS 2 bag (a rosbag2 sqlite3 file written here, CDR as rclcpp serialises it: sensor_msgs/msg/JointState
and corimp/msg/StepOutcome) convert to the same dataset bit for bit. A bad request fails with one line and leaves
no file."""
import os
import pathlib
import subprocess
import sys

import h5py
import numpy as np

from check_lib import Checklist, parse_arguments
from rosbag2_writer import cdr_joint_state, cdr_step_outcome, write_db3

ROOT = pathlib.Path(__file__).resolve().parent.parent
KEYS = ("observations", "actions", "rewards", "terminals", "timeouts", "next_observations", "infos/qpos",
        "infos/qvel", "action_mask")
check = Checklist()


def episodes(f):
    ends = np.flatnonzero(f["terminals"][:] | f["timeouts"][:])
    return list(zip(np.concatenate([[0], ends[:-1] + 1]), ends + 1))


def ros2_copy(bag_path, db3_path):
    """the ROS 1 bag's messages, record times and all, as a rosbag2 sqlite3 file"""
    import rosbag
    messages = []
    with rosbag.Bag(str(bag_path)) as bag:
        for topic, msg, time in bag.read_messages():
            stamp = msg.header.stamp
            if msg._type == "sensor_msgs/JointState":
                data = cdr_joint_state(stamp.secs, stamp.nsecs, msg.name, msg.position, msg.velocity, msg.effort,
                                       msg.header.frame_id)
            else:
                data = cdr_step_outcome(stamp.secs, stamp.nsecs, msg.reward, msg.terminated, msg.truncated,
                                        msg.header.frame_id)
            package, name = msg._type.split("/")
            messages.append((topic, f"{package}/msg/{name}", time.to_nsec(), data))
    write_db3(str(db3_path), messages)
    return len({m[0] for m in messages})


def same_through_ros2(args, ros):
    bag = args.work / "bags" / "hopper-sim.bag"
    db3 = args.work / "hopper-sim.db3"
    topics = ros2_copy(bag, db3)
    converted = args.work / "hopper-ros2.hdf5"
    result = subprocess.run([str(args.bin / "bag_to_hdf5"), str(db3), "-o", str(converted), "--config",
                             str(ROOT / "config" / "converter_sim_hopper.yaml"), "--quiet"],
                            capture_output=True, text=True)
    check(result.returncode == 0, f"bag_to_hdf5 of the ROS 2 copy ({topics} topics): {result.stderr.strip()}")
    if result.returncode != 0:
        return
    with h5py.File(ros, "r") as f, h5py.File(converted, "r") as g:
        for key in KEYS:
            check(f[key].dtype == g[key].dtype and f[key][()].tobytes() == g[key][()].tobytes(),
                  f"the ROS 2 bag of the same messages: {key} bit for bit the ROS 1 bag's")


def main():
    args = parse_arguments()
    args.bin, args.work = pathlib.Path(args.bin), pathlib.Path(args.work)
    build = args.bin.resolve().parent
    env = dict(os.environ, BUILD_DIR=str(build))
    ros = args.work / "hopper-ros.hdf5"
    # Real time: on a loaded machine rosbag record loses messages at higher speeds (and those episodes are left out).
    record = [sys.executable, str(ROOT / "scripts" / "record_sim_dataset.py"), "--env", "hopper", "--policy",
              str(ROOT / "policies" / "hopper-medium.h5"), "--seed", "3", "--real-time-factor", "1"]
    result = subprocess.run(record + ["--episodes", "3", "--out", str(ros), "--bags-dir", str(args.work / "bags")],
                            env=env, capture_output=True, text=True)
    print(result.stdout.strip(), result.stderr.strip())
    check(result.returncode == 0 and ros.exists(), "record_sim_dataset.py recorded and converted 3 episodes")
    if check.failed:
        return check.exit_code()

    with h5py.File(ros, "r") as f:
        kept = episodes(f)
        rows = f["observations"].shape[0]
        check(1 <= len(kept) <= 3, f"{len(kept)} of 3 episodes recorded whole, {rows} rows")
        # make_dataset's same-seed rollout, long enough to hold the 3 episodes (they are at most 1000 steps)
        made = args.work / "hopper-made.hdf5"
        subprocess.run([str(args.bin / "make_dataset"), "--env", "hopper", "--quality", "medium", "--size", "3000",
                        "--seed", "3", str(made)], check=True, capture_output=True)
        with h5py.File(made, "r") as g:
            check(f["observations"].shape[1:] == g["observations"].shape[1:] and
                  f["actions"].shape[1:] == g["actions"].shape[1:] and
                  f["infos/qpos"].shape[1:] == g["infos/qpos"].shape[1:],
                  "dims are make_dataset's (observations 11, actions 3, qpos 6)")
            for key in KEYS:
                check(f[key].dtype == g[key].dtype, f"{key} is {g[key].dtype}, as make_dataset writes it")
            starts = {g["observations"][a].tobytes(): (a, b) for a, b in episodes(g)}
            for number, (a, b) in enumerate(kept):
                match = starts.get(f["observations"][a].tobytes())
                check(match is not None and match[1] - match[0] == b - a,
                      f"episode {number} ({b - a} rows) starts where one of make_dataset's of that length starts")
                if match is None:
                    continue
                c, d = match
                for key in KEYS:
                    check(np.array_equal(f[key][a:b], g[key][c:d]), f"episode {number}: {key} equal to make_dataset's")
                ret = float(f["rewards"][a:b].sum())
                end = "a fall (terminal)" if f["terminals"][b - 1] else "the time limit (timeout)"
                check(f["terminals"][b - 1] != f["timeouts"][b - 1], f"episode {number} ends by {end}")
                # the medium policy's returns: D4RL's hopper-medium episodes score about 1000-3200
                check(500 < ret < 3500, f"episode {number}: return {ret:.1f} is a medium policy's")

    same_through_ros2(args, ros)

    # bad input: one line, exit 1, nothing written
    bad = args.work / "never.hdf5"
    for extra, what in ((["--episodes", "0"], "--episodes 0"), (["--episodes", "1", "--policy", "/nonexistent.h5"],
                                                                "a missing policy")):
        result = subprocess.run(record + extra + ["--out", str(bad)], env=env, capture_output=True, text=True)
        check(result.returncode == 1 and len(result.stderr.strip().splitlines()) == 1 and not bad.exists(),
              f"{what}: one line ({result.stderr.strip()}), exit 1, no file")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
