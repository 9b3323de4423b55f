#!/usr/bin/env python3
"""The python rosbag + h5py peer of bag_to_hdf5: the same conversion for record time and zero-order
hold (joint positions and velocities from a JointState topic, per-joint Float64 effort commands,
stale commands masked, joint-state gaps ending episodes), streamed with chunked h5py appends.

  peer_bag_to_hdf5.py BAG... -o OUT.hdf5 --joints a,b --topic-pattern /{joint}/command
      --rate 100 --stale-after 0.05 --gap 0.5

check_bag_python.py compares its output with bag_to_hdf5's bit for bit; bench_bag_to_hdf5 times both.
"""
import argparse
import heapq
import math
import os
import sys
import time

import h5py
import numpy as np
import rosbag

BLOCK = 4096


class Writer:
    """Appends blocks of rows to resizable, chunked datasets (the D4RL keys plus action_mask)."""

    def __init__(self, path, state_dim, action_dim, joints):
        self.file = h5py.File(path, "w")
        self.columns = {}
        for key, width, dtype in [("observations", state_dim, np.float32), ("next_observations", state_dim, np.float32),
                                  ("actions", action_dim, np.float32), ("action_mask", action_dim, np.uint8),
                                  ("rewards", 0, np.float32), ("terminals", 0, bool), ("timeouts", 0, bool),
                                  ("infos/qpos", joints, np.float32), ("infos/qvel", joints, np.float32)]:
            shape, maxshape, chunks = ((0, width), (None, width), (BLOCK, width)) if width else ((0,), (None,), (BLOCK,))
            self.columns[key] = self.file.create_dataset(key, shape, dtype, maxshape=maxshape, chunks=chunks)
        self.rows = 0

    def append(self, block):
        n = len(block["rewards"])
        for key, values in block.items():
            column = self.columns[key]
            column.resize(self.rows + n, axis=0)
            column[self.rows:self.rows + n] = values
        self.rows += n

    def close(self):
        self.file.close()


class Converter:
    def __init__(self, joints, action_topics, rate, stale_after, gap, writer):
        self.joints = joints
        self.action_topics = {topic: j for j, topic in enumerate(action_topics)}
        self.period = round(1e9 / rate)
        self.stale = round(stale_after * 1e9)
        self.gap = round(gap * 1e9)
        self.writer = writer
        n = len(joints)
        self.position = [None] * n  # (time, value) of the last message per channel
        self.velocity = [None] * n
        self.effort = [None] * len(action_topics)
        self.t0 = None
        self.k = 0
        self.previous = None  # (observation, qpos, qvel, action, mask) of the last sample
        self.block = []
        self.dropped = 0

    def joint_state(self, t, message):
        index = {name: i for i, name in enumerate(message.name)}
        for j, joint in enumerate(self.joints):
            if joint in index:
                if message.position:
                    self.position[j] = (t, message.position[index[joint]])
                if message.velocity:
                    self.velocity[j] = (t, message.velocity[index[joint]])
        if self.t0 is None and all(self.position) and all(self.velocity):
            self.t0 = t

    def command(self, t, topic, message):
        self.effort[self.action_topics[topic]] = (t, message.data)

    def emit_before(self, t):
        """Samples every grid point before t (all messages up to it have been read)."""
        if self.t0 is None:
            return
        while self.t0 + self.k * self.period < t:
            self.sample(self.t0 + self.k * self.period)
            self.k += 1

    def sample(self, g):
        channels = self.position + self.velocity
        if any(c is None or g - c[0] > self.gap for c in channels):
            self.dropped += 1
            self.end_segment()
            return
        qpos = np.array([c[1] for c in self.position], np.float32)
        qvel = np.array([c[1] for c in self.velocity], np.float32)
        mask = np.array([c is not None and g - c[0] <= self.stale and math.isfinite(c[1]) for c in self.effort],
                        np.uint8)
        action = np.array([c[1] if m else 0.0 for c, m in zip(self.effort, mask)], np.float32)
        observation = np.concatenate([qpos, qvel])
        if self.previous is not None:
            obs, pos, vel, act, msk = self.previous
            self.block.append([obs, act, msk, observation, pos, vel, False])
            if len(self.block) > BLOCK:
                self.flush(keep_last=True)
        self.previous = (observation, qpos, qvel, action, mask)

    def end_segment(self):
        if self.block and self.previous is not None and self.block[-1][-1] is False:
            self.block[-1][-1] = True
        self.previous = None

    def flush(self, keep_last=False):
        rows = self.block[:-1] if keep_last else self.block
        if rows:
            self.writer.append({
                "observations": np.stack([r[0] for r in rows]), "actions": np.stack([r[1] for r in rows]),
                "action_mask": np.stack([r[2] for r in rows]), "next_observations": np.stack([r[3] for r in rows]),
                "infos/qpos": np.stack([r[4] for r in rows]), "infos/qvel": np.stack([r[5] for r in rows]),
                "rewards": np.zeros(len(rows), np.float32), "terminals": np.zeros(len(rows), bool),
                "timeouts": np.array([r[6] for r in rows], bool)})
        self.block = self.block[-1:] if keep_last else []

    def finish(self):
        if self.t0 is not None:
            end = min(c[0] for c in self.position + self.velocity)
            self.emit_before(end + 1)
        self.end_segment()
        self.flush()


def messages(paths, topics):
    """All bags' messages in record-time order (what one rosbag::View over several bags yields)."""
    bags = [rosbag.Bag(path) for path in paths]
    streams = [((t.to_nsec(), i, topic, message) for topic, message, t in bag.read_messages(topics=topics))
               for i, bag in enumerate(bags)]
    for t, _, topic, message in heapq.merge(*streams, key=lambda item: (item[0], item[1])):
        yield t, topic, message


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("bags", nargs="+")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--joints", required=True)
    parser.add_argument("--joint-states", default="/joint_states")
    parser.add_argument("--topic-pattern", default="/{joint}/command")
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--stale-after", type=float, default=0.05)
    parser.add_argument("--gap", type=float, default=0.5)
    args = parser.parse_args()
    joints = args.joints.split(",")
    action_topics = [args.topic_pattern.replace("{joint}", joint) for joint in joints]
    writer = Writer(args.output, 2 * len(joints), len(joints), len(joints))
    converter = Converter(joints, action_topics, args.rate, args.stale_after, args.gap, writer)
    started = time.perf_counter()
    count = 0
    for t, topic, message in messages(args.bags, [args.joint_states] + action_topics):
        converter.emit_before(t)
        if topic == args.joint_states:
            converter.joint_state(t, message)
        else:
            converter.command(t, topic, message)
        count += 1
    converter.finish()
    writer.close()
    seconds = time.perf_counter() - started
    print(f"{args.output}: {writer.rows} rows from {count} messages in {seconds:.2f} s ({count / seconds:.0f} msgs/s)")


if __name__ == "__main__":
    sys.exit(main())
