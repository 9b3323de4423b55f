#!/usr/bin/env python3
"""The h5py side of bench_hdf5_io: writes and reads the same arrays with h5py, prints JSON timings."""
import argparse
import json
import time

import h5py

parser = argparse.ArgumentParser()
parser.add_argument("--source", required=True, help="corimp's uncompressed file: the same arrays are written")
parser.add_argument("--path", required=True)
parser.add_argument("--gzip", type=int, default=0)
args = parser.parse_args()
KEYS = ["observations", "actions", "rewards", "terminals", "timeouts", "next_observations", "action_mask",
        "infos/qpos", "infos/qvel"]
with h5py.File(args.source, "r") as source:
    arrays = {key: source[key][()] for key in KEYS}
compression = {"compression": "gzip", "compression_opts": args.gzip} if args.gzip else {}
start = time.perf_counter()
with h5py.File(args.path, "w") as f:
    for key, value in arrays.items():
        f.create_dataset(key, data=value, chunks=True, **compression)
write_seconds = time.perf_counter() - start
start = time.perf_counter()
with h5py.File(args.path, "r") as f:
    loaded = {key: f[key][()] for key in arrays}
read_seconds = time.perf_counter() - start
assert loaded["actions"].shape == arrays["actions"].shape
print(json.dumps({"write_seconds": write_seconds, "read_seconds": read_seconds}))
