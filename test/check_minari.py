#!/usr/bin/env python3
"""Minari both ways, checked with h5py and json against a transcription of Minari 0.5's own reader.

Minari cannot be installed here, so `MinariReader` below transcribes what Minari 0.5 runs to load a dataset
(Farama-Foundation/Minari 0.5.x): minari/dataset/minari_storage.py (MinariStorage.read_raw_metadata, .read),
minari/dataset/_storages/hdf5_storage.py (HDF5Storage.__init__, get_episodes, _decode_space, _decode_infos,
get_episode_metadata), minari/dataset/minari_dataset.py (MinariDataset.__init__: dataset_id, minari_version in
supported_dataset_versions, env_spec), minari/serialization.py (deserialize_space for Box), minari/__init__.py
0.5.1 (supported_dataset_versions) and minari/utils.py (get_normalized_score). gymnasium.spaces.Box and EnvSpec
are replaced by the checks their constructors make on what Minari hands them.

Checked: a make_dataset file and a corrupted-and-repaired file (mask, action_std, qpos/qvel) export to Minari;
the reader loads them; episodes, spaces (±inf as Python's json writes them), ref scores and env spec match the
source; Minari -> ours gives the source back bit for bit; every dataset-reading tool takes the Minari
directory, also one written the way Minari's own writer does; bad input is one line, a non-zero exit and no
dataset left behind.
"""
import json
import os
import shutil

import h5py
import numpy as np

import check_lib
from check_lib import check, parse_arguments, path_in, tool

# minari/__init__.py, Minari 0.5.1
SUPPORTED_DATASET_VERSIONS = {"0.4.0", "0.4.1", "0.4.2", "0.4.3", "0.5.0", "0.5.1"}
# gymnasium.envs.registration.EnvSpec's fields (Gymnasium 1.0), which EnvSpec(**json.loads(text)) accepts
ENV_SPEC_FIELDS = {"id", "entry_point", "reward_threshold", "nondeterministic", "max_episode_steps", "order_enforce",
                   "disable_env_checker", "kwargs", "additional_wrappers", "vector_entry_point"}
D4RL_COLUMNS = ["observations", "actions", "rewards", "terminals", "timeouts", "next_observations", "action_mask",
                "action_std", "infos/qpos", "infos/qvel"]


class Box:
    """What gymnasium.spaces.Box(low, high, shape, dtype) keeps and checks of minari/serialization.py's dict."""

    def __init__(self, serialized):
        space = json.loads(serialized)  # type_value_dispatch.__call__: json.loads of a str
        check(space["type"] == "Box", f"space type {space['type']}, expected Box")
        self.shape = tuple(space["shape"])
        self.dtype = np.dtype(space["dtype"])
        self.low = np.array(space["low"]).astype(self.dtype)
        self.high = np.array(space["high"]).astype(self.dtype)
        check(self.low.shape == self.shape and self.high.shape == self.shape, f"Box bounds vs shape {self.shape}")
        check(bool(np.all(self.low <= self.high)), "Box low > high")


class MinariReader:
    """Minari 0.5's MinariDataset(data_path) over HDF5Storage, as far as loading and get_episodes go."""

    def __init__(self, data_path):
        # MinariStorage.read_raw_metadata
        check(os.path.isdir(data_path), f"The data path {data_path} doesn't exist")
        metadata_file = os.path.join(data_path, "metadata.json")
        check(os.path.exists(metadata_file), f"No data found in data path {data_path}")
        with open(metadata_file) as f:
            metadata = json.load(f)
        self.raw = metadata
        # MinariStorage.read: the spaces are serialised strings
        check(isinstance(metadata["observation_space"], str), "observation_space is not a str")
        check(isinstance(metadata["action_space"], str), "action_space is not a str")
        self.observation_space = Box(metadata["observation_space"])
        self.action_space = Box(metadata["action_space"])
        check(metadata["data_format"] == "hdf5", "get_minari_storage: data_format")
        # HDF5Storage.__init__
        self.file_path = os.path.join(data_path, "main_data.hdf5")
        check(os.path.exists(self.file_path), f"No data found in data path {data_path}")
        # MinariDataset.__init__
        check(isinstance(metadata["dataset_id"], str), "dataset_id is not a str")
        check(isinstance(metadata["minari_version"], str), "minari_version is not a str")
        check(metadata["minari_version"] in SUPPORTED_DATASET_VERSIONS,
              f"Minari 0.5 does not support datasets of Minari {metadata['minari_version']}")
        env_spec = metadata.get("env_spec")
        if env_spec is not None:
            check(isinstance(env_spec, str), "env_spec is not a str")
            env_spec = (env_spec.replace('"order_enforce": true,', "").replace('"apply_api_compatibility": false,', "")
                        .replace('"autoreset": false, ', ""))
            fields = json.loads(env_spec)  # EnvSpec.from_json
            check(set(fields) <= ENV_SPEC_FIELDS, f"env_spec fields {set(fields) - ENV_SPEC_FIELDS} unknown to EnvSpec")
            self.env_spec = fields
        else:
            self.env_spec = None
        self.total_episodes = metadata["total_episodes"]
        self.total_steps = metadata["total_steps"]
        check(isinstance(self.total_episodes, int) and isinstance(self.total_steps, int), "totals are not ints")

    def _decode_infos(self, infos):
        result = {}
        for key, value in infos.items():
            if isinstance(value, h5py.Group):
                result[key] = self._decode_infos(value)
            elif isinstance(value, h5py.Dataset):
                result[key] = value[()]
            else:
                raise check_lib.CheckFailed("Infos are in an unsupported format")
        return result

    def get_episodes(self, episode_indices):
        outs = []
        with h5py.File(self.file_path, "r") as file:
            for ep_idx in episode_indices:
                ep_group = file[f"episode_{ep_idx}"]
                check(isinstance(ep_group, h5py.Group), f"episode_{ep_idx} is not a group")
                infos = self._decode_infos(ep_group["infos"]) if "infos" in ep_group else None
                ep = {"id": ep_idx, "observations": ep_group["observations"][()], "actions": ep_group["actions"][()],
                      "infos": infos}
                for key in ("rewards", "terminations", "truncations"):
                    ep[key] = ep_group[key][:]
                outs.append(ep)
        return outs

    def get_episode_metadata(self, episode_indices):
        with h5py.File(self.file_path, "r") as file:
            return [dict(file[f"episode_{ep_idx}"].attrs) for ep_idx in episode_indices]

    def get_normalized_score(self, returns):
        # minari/utils.py get_normalized_score
        ref_min, ref_max = self.raw["ref_min_score"], self.raw["ref_max_score"]
        return (returns - ref_min) / (ref_max - ref_min)


def read_columns(path):
    with h5py.File(path, "r") as f:
        columns = {key: f[key][()] for key in D4RL_COLUMNS if key in f}
        metadata = {key: (value.decode() if isinstance(value, bytes) else str(value))
                    for key, value in f["metadata"].attrs.items()}
    return columns, metadata


def same_bits(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def check_export(args, source, root, dataset_id, env, action_low, action_high):
    """The Minari export of `source` loads with MinariReader and holds exactly the source's data."""
    tool(args.bin, "dataset_convert", source, root, "--to", "minari", "--dataset-id", dataset_id)
    data_path = os.path.join(root, dataset_id, "data")
    reader = MinariReader(data_path)
    columns, metadata = read_columns(source)
    n, state_dim = columns["observations"].shape
    action_dim = columns["actions"].shape[1]
    check(reader.raw["dataset_id"] == dataset_id, "dataset_id")
    check(reader.total_steps == n, f"total_steps {reader.total_steps}, source has {n} rows")

    # Spaces as minari/serialization.py writes them: json.dumps of low.tolist(), inf as Infinity.
    obs_low = np.full(state_dim, -np.inf, np.float32)
    expected_obs = json.dumps({"type": "Box", "dtype": "float32", "shape": [state_dim], "low": obs_low.tolist(),
                               "high": (-obs_low).tolist()})
    check(reader.raw["observation_space"] == expected_obs,
          f"observation_space {reader.raw['observation_space'][:80]} is not Minari's serialisation")
    check("-Infinity" in reader.raw["observation_space"], "unbounded observations are not written as -Infinity")
    check(bool(np.all(reader.action_space.low == np.float32(action_low)) and
               np.all(reader.action_space.high == np.float32(action_high))),
          f"action Box {reader.action_space.low} .. {reader.action_space.high}")

    episodes = reader.get_episodes(range(reader.total_episodes))
    attrs = reader.get_episode_metadata(range(reader.total_episodes))
    at = 0
    returns = []
    for ep, attr in zip(episodes, attrs):
        t = len(ep["rewards"])
        check(int(attr["id"]) == ep["id"] and int(attr["total_steps"]) == t, f"episode_{ep['id']} attrs {attr}")
        check(ep["observations"].shape == (t + 1, state_dim), f"episode_{ep['id']} observations shape")
        for key in ("actions", "terminations", "truncations"):
            check(len(ep[key]) == t, f"episode_{ep['id']} {key} has {len(ep[key])} rows, {t} steps")
        rows = slice(at, at + t)
        check(same_bits(ep["observations"][:-1], columns["observations"][rows]), f"episode_{ep['id']} observations")
        check(same_bits(ep["observations"][1:], columns["next_observations"][rows]), f"episode_{ep['id']} next states")
        check(same_bits(ep["actions"], columns["actions"][rows]), f"episode_{ep['id']} actions")
        check(same_bits(ep["rewards"], columns["rewards"][rows]), f"episode_{ep['id']} rewards")
        check(np.array_equal(ep["terminations"], columns["terminals"][rows]), f"episode_{ep['id']} terminations")
        check(np.array_equal(ep["truncations"], columns["timeouts"][rows]), f"episode_{ep['id']} truncations")
        # An episode ends where the source's does (terminal, timeout, or the next state is not the next row's).
        last = at + t - 1
        ends = (columns["terminals"][last] or columns["timeouts"][last] or last + 1 == n or
                columns["next_observations"][last].tobytes() != columns["observations"][last + 1].tobytes())
        check(bool(ends), f"episode_{ep['id']} ends at row {last}, which does not end an episode")
        # infos as Minari aligns them: row 0 is the reset's, row k + 1 step k's.
        mask = ep["infos"]["action_mask"]
        check(mask.shape == (t + 1, action_dim) and bool(np.all(mask[0] == 1)), f"episode_{ep['id']} infos mask row 0")
        check(same_bits(mask[1:], columns["action_mask"][rows]), f"episode_{ep['id']} infos/action_mask")
        check(("action_std" in ep["infos"]) == ("action_std" in columns), "infos/action_std present iff the source's")
        if "action_std" in columns:
            std = ep["infos"]["action_std"]
            check(bool(np.all(std[0] == 0)) and same_bits(std[1:], columns["action_std"][rows]),
                  f"episode_{ep['id']} infos/action_std")
        returns.append(float(np.sum(ep["rewards"], dtype=np.float64)))
        at += t
    check(at == n, f"episodes hold {at} steps, the source {n}")

    if env:
        check(reader.env_spec is not None and reader.env_spec["max_episode_steps"] == 1000, "env_spec")
        gym_id = {"hopper": "Hopper-v4", "halfcheetah": "HalfCheetah-v4", "walker2d": "Walker2d-v4"}[env]
        check(reader.env_spec["id"] == gym_id, f"env_spec id {reader.env_spec['id']}, expected {gym_id}")
        # Minari's normalised score over the episodes is dataset_info's D4RL-normalised mean (over 100).
        info_json = os.path.join(args.work, "info.json")
        tool(args.bin, "dataset_info", source, "--json", info_json)
        with open(info_json) as f:
            ours = json.load(f)["return_normalized_mean"]
        minari_score = 100 * float(np.mean(reader.get_normalized_score(np.array(returns))))
        check(abs(minari_score - ours) < 1e-6 * max(1.0, abs(ours)), f"normalised score {minari_score} vs {ours}")
    description = reader.raw["description"]
    for key, value in metadata.items():
        check(f"{key}={value}" in description, f"description does not name metadata {key}")
    check(reader.raw["corimp_metadata"] == metadata, "corimp_metadata is not the source's metadata")

    # Back to ours: bit for bit every column and the metadata.
    back = os.path.join(args.work, os.path.basename(source) + ".back.hdf5")
    tool(args.bin, "dataset_convert", os.path.join(root, dataset_id), back, "--to", "d4rl")
    back_columns, back_metadata = read_columns(back)
    check(set(back_columns) == set(columns), f"columns {sorted(back_columns)} vs {sorted(columns)}")
    for key, values in columns.items():
        check(same_bits(back_columns[key], values), f"round trip changed '{key}'")
    check(back_metadata == metadata, f"round trip changed the metadata: {back_metadata} vs {metadata}")
    return data_path


def write_repaired(path, rng):
    """A repaired file as impute_dataset writes one: mask, imputed values, action_std, qpos/qvel, and bounds
    that are not round numbers (their Python repr), two episodes end to end without a flag between them."""
    n, s, a = 300, 5, 3
    obs = rng.standard_normal((n, s)).astype(np.float32)
    nxt = np.roll(obs, -1, axis=0)
    nxt[149] = rng.standard_normal(s)  # a break: row 150 starts another episode
    nxt[-1] = rng.standard_normal(s)
    timeouts = np.zeros(n, bool)
    timeouts[99] = True
    terminals = np.zeros(n, bool)
    terminals[219] = True
    mask = (rng.uniform(size=(n, a)) > 0.3).astype(np.uint8)
    std = np.where(mask == 0, rng.uniform(0.01, 0.2, (n, a)), 0).astype(np.float32)
    with h5py.File(path, "w") as f:
        f["observations"] = obs
        f["actions"] = rng.uniform(-0.39, 87.4, (n, a)).astype(np.float32)
        f["rewards"] = rng.standard_normal(n).astype(np.float32)
        f["terminals"] = terminals
        f["timeouts"] = timeouts
        f["next_observations"] = nxt
        f["action_mask"] = mask
        f["action_std"] = std
        f["infos/qpos"] = rng.standard_normal((n, 6)).astype(np.float32)
        f["infos/qvel"] = rng.standard_normal((n, 6)).astype(np.float32)
        f.create_group("metadata")
        f["metadata"].attrs["imputed_by"] = "corimp_ctx (uncertainty gaussian)"
        f["metadata"].attrs["missing_spec"] = '{"pattern": "entry", "rate": 0.3}'
        f["metadata"].attrs["action_low"] = "-0.4,-0.4,1e-05"
        f["metadata"].attrs["action_high"] = "87.5,87.5,87.5"
    return path


def write_foreign(data_path, rng):
    """A dataset as Minari's own writer lays it out (MinariStorage.new + HDF5Storage.update_episodes from a
    DataCollector): float64 observations and rewards, infos without our keys, no corimp_metadata."""
    os.makedirs(data_path)
    lengths = [40, 25, 60]
    with h5py.File(os.path.join(data_path, "main_data.hdf5"), "w", track_order=True) as f:
        for i, t in enumerate(lengths):
            g = f.create_group(f"episode_{i}")
            g.attrs["id"] = i
            g.attrs["seed"] = 100 + i
            g.attrs["total_steps"] = t
            g.create_dataset("observations", data=rng.standard_normal((t + 1, 17)), chunks=True, maxshape=(None, 17))
            g.create_dataset("actions", data=rng.uniform(-1, 1, (t, 6)).astype(np.float32), chunks=True,
                             maxshape=(None, 6))
            g.create_dataset("rewards", data=rng.standard_normal(t), chunks=True, maxshape=(None,))
            g.create_dataset("terminations", data=np.zeros(t, bool), chunks=True, maxshape=(None,))
            g.create_dataset("truncations", data=np.arange(t) == t - 1, chunks=True, maxshape=(None,))
            g.create_dataset("infos/reward_run", data=rng.standard_normal(t + 1), chunks=True, maxshape=(None,))
    box = lambda d, lo, hi, dtype: json.dumps({"type": "Box", "dtype": dtype, "shape": [d],
                                               "low": np.full(d, lo).tolist(), "high": np.full(d, hi).tolist()})
    metadata = {"total_episodes": len(lengths), "total_steps": sum(lengths), "data_format": "hdf5",
                "observation_space": box(17, -np.inf, np.inf, "float64"), "action_space": box(6, -1.0, 1.0, "float32"),
                "env_spec": json.dumps({"id": "HalfCheetah-v5", "entry_point": "x:y", "max_episode_steps": 1000}),
                "dataset_id": "mujoco/halfcheetah/simple-v0", "minari_version": "0.5.1"}
    with open(os.path.join(data_path, "metadata.json"), "w") as f:
        json.dump(metadata, f)
    return lengths


def expect_failure(args, fragment, *command, leftovers_in=None):
    """check_lib's, and nothing at all left in the folder `leftovers_in`"""
    check_lib.expect_failure(args.bin, fragment, *command)
    where = " ".join(command)
    if leftovers_in is not None:
        entries = os.listdir(leftovers_in) if os.path.isdir(leftovers_in) else []
        check(not entries, f"{where}: left {entries} in {leftovers_in}")


def main():
    args = parse_arguments()
    w = path_in(args.work)
    rng = np.random.default_rng(0)
    root = w("minari_root")
    os.makedirs(root)

    # 1. make_dataset's hopper (terminals and timeouts), corrupted: env spec, ref scores, [-1, 1] actions.
    made = w("hopper-medium.hdf5")
    tool(args.bin, "make_dataset", "--env", "hopper", "--quality", "medium", "--size", "2000", "--seed", "0", "--quiet",
         made)
    gappy = w("hopper-gappy.hdf5")
    tool(args.bin, "corrupt_dataset", made, gappy, "--dims", "1", "--rate", "0.4", "--pattern", "burst", "--seed", "1")
    hopper_path = check_export(args, gappy, root, "corimp/hopper/medium-v0", "hopper", -1.0, 1.0)
    # 2. A repaired file: imputed values kept, action_std, qpos/qvel, odd bounds written as Python writes them.
    repaired = write_repaired(w("repaired.hdf5"), rng)
    check_export(args, repaired, root, "corimp/robot/repaired-v1", None, [-0.4, -0.4, 1e-05], 87.5)
    with open(os.path.join(root, "corimp/robot/repaired-v1/data/metadata.json")) as f:
        action_space = json.load(f)["action_space"]
    expected = json.dumps({"type": "Box", "dtype": "float32", "shape": [3],
                           "low": np.array([-0.4, -0.4, 1e-05], np.float32).tolist(),
                           "high": np.full(3, 87.5, np.float32).tolist()})
    check(action_space == expected, f"action_space {action_space}, Minari writes {expected}")

    # 3. Every dataset-reading tool takes a Minari directory (ours, and one laid out by Minari's writer).
    info = tool(args.bin, "dataset_info", os.path.join(root, "corimp/hopper/medium-v0")).stdout
    check("rows 2000" in info and "action mask: from file" in info, f"dataset_info on Minari: {info}")
    tool(args.bin, "corrupt_dataset", hopper_path, w("from-minari.hdf5"), "--dims", "1", "--rate", "0.2")
    tool(args.bin, "impute_dataset", hopper_path, w("imputed.hdf5"), "--method", "mean")
    tool(args.bin, "dcor_matrix", hopper_path)
    foreign = w("foreign_root", "mujoco", "halfcheetah", "simple-v0")
    lengths = write_foreign(os.path.join(foreign, "data"), rng)
    info = tool(args.bin, "dataset_info", foreign).stdout
    check(f"rows {sum(lengths)}" in info and f"episodes {len(lengths)}" in info, f"foreign dataset_info: {info}")
    check("env = halfcheetah" in info and "D4RL-normalised" in info, f"foreign env not recognised: {info}")
    tool(args.bin, "dataset_convert", foreign, w("foreign.hdf5"), "--to", "d4rl")
    with h5py.File(w("foreign.hdf5"), "r") as f, h5py.File(os.path.join(foreign, "data", "main_data.hdf5"), "r") as m:
        obs = np.concatenate([m[f"episode_{i}/observations"][:-1] for i in range(len(lengths))]).astype(np.float32)
        check(np.array_equal(f["observations"][()], obs), "foreign observations")
        check(np.array_equal(f["timeouts"][()], np.concatenate([m[f"episode_{i}/truncations"][()]
                                                                 for i in range(len(lengths))])), "foreign timeouts")
        check(bool(np.all(f["action_mask"][()] == 1)), "a dataset without infos/action_mask is all observed")

    # 4. scripts/export_minari.sh on a tiny size: nine datasets, each loads, medium-expert holds both halves.
    exported = w("export_root")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "export_minari.sh")
    check_lib.run(["bash", script, exported, 150, 0], env={**os.environ, "BIN": args.bin})
    for env in ("halfcheetah", "hopper", "walker2d"):
        for quality, rows in (("medium", 150), ("medium-expert", 300), ("expert", 150)):
            reader = MinariReader(os.path.join(exported, "corimp", env, f"{quality}-v0", "data"))
            check(reader.total_steps == rows, f"{env} {quality}: {reader.total_steps} steps, expected {rows}")
            check(reader.raw["corimp_metadata"]["env"] == env and "ref_max_score" in reader.raw, f"{env} metadata")
    leftovers = [name for name in os.listdir(exported) if name != "corimp"]
    check(not leftovers, f"export_minari.sh left {leftovers}")

    # 5. Bad input: one line, non-zero exit, nothing (half-)written.
    bad_root = w("bad_root")
    os.makedirs(bad_root)
    expect_failure(args, "no such file", "dataset_convert", w("absent.hdf5"), bad_root, "--to", "minari",
                   "--dataset-id", "x/y-v0", leftovers_in=bad_root)
    os.makedirs(w("empty_dir"))
    expect_failure(args, "without data/metadata.json", "dataset_info", w("empty_dir"))
    expect_failure(args, "expected (namespace/)name-vN", "dataset_convert", gappy, bad_root, "--to", "minari",
                   "--dataset-id", "no-version", leftovers_in=bad_root)
    expect_failure(args, "already exists", "dataset_convert", gappy, root, "--to", "minari", "--dataset-id",
                   "corimp/hopper/medium-v0")
    broken = w("broken_root", "corimp", "hopper", "medium-v0")
    shutil.copytree(os.path.join(root, "corimp/hopper/medium-v0"), broken)
    with h5py.File(os.path.join(broken, "data", "main_data.hdf5"), "a") as f:
        actions = f["episode_1/actions"][()]
        del f["episode_1/actions"]
        f["episode_1/actions"] = actions[:-1]
    out_dir = w("out_after_broken")
    os.makedirs(out_dir)
    expect_failure(args, "episode_1: 'actions' has", "dataset_convert", broken, os.path.join(out_dir, "x.hdf5"),
                   "--to", "d4rl", leftovers_in=out_dir)
    expect_failure(args, "episode_1: 'actions' has", "dataset_convert", broken, out_dir, "--to", "minari",
                   "--dataset-id", "a/b-v0", leftovers_in=out_dir)
    with open(os.path.join(broken, "data", "metadata.json")) as f:
        metadata = json.load(f)
    metadata["observation_space"] = json.dumps({"type": "Dict", "subspaces": {}})
    with open(os.path.join(broken, "data", "metadata.json"), "w") as f:
        json.dump(metadata, f)
    expect_failure(args, "expected a Box", "dataset_info", broken)
    metadata["data_format"] = "arrow"
    with open(os.path.join(broken, "data", "metadata.json"), "w") as f:
        json.dump(metadata, f)
    expect_failure(args, "expected hdf5", "dataset_info", broken)
    print("check_minari: ok (make_dataset hopper and a repaired file: Minari 0.5 reader, episodes, spaces, "
          "ref scores, round trip bit for bit; a Minari-written dataset read by every tool; bad input refused)")


if __name__ == "__main__":
    main()
