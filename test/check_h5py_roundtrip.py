#!/usr/bin/env python3
"""Cross-check corimp's HDF5 datasets against h5py, the reference reader D4RL itself uses.

A D4RL-layout file written by h5py (bool terminals, gzip, infos/, metadata/) goes through corimp's
tools; what they write must load in h5py with D4RL's keys, dtypes and shapes and identical values.
Also checks impute_dataset's Mean fill and RMSE and dcor_matrix against numpy on the same arrays.
"""
import json
import os

import h5py
import numpy as np

from check_lib import check, parse_arguments, tool

D4RL_KEYS = {"observations": np.float32, "actions": np.float32, "rewards": np.float32,
             "terminals": np.bool_, "timeouts": np.bool_, "next_observations": np.float32}


def write_d4rl_file(path, rng, n=3000, state_dim=17, action_dim=6):
    obs = rng.standard_normal((n, state_dim)).astype(np.float32)
    z = rng.standard_normal(n)
    actions = np.tanh(np.outer(z, np.linspace(-1, 1, action_dim)) + 0.3 * rng.standard_normal((n, action_dim)))
    terminals = np.zeros(n, bool)
    timeouts = np.zeros(n, bool)
    timeouts[999::1000] = True
    terminals[1500] = True
    with h5py.File(path, "w") as f:
        f.create_dataset("observations", data=obs, compression="gzip")
        f.create_dataset("actions", data=actions.astype(np.float32), compression="gzip")
        f.create_dataset("rewards", data=rng.standard_normal(n).astype(np.float32), compression="gzip")
        f.create_dataset("terminals", data=terminals, compression="gzip")
        f.create_dataset("timeouts", data=timeouts, compression="gzip")
        f.create_dataset("next_observations", data=np.roll(obs, -1, axis=0), compression="gzip")
        f.create_dataset("infos/qpos", data=rng.standard_normal((n, 9)).astype(np.float32))
        f.create_dataset("infos/qvel", data=rng.standard_normal((n, 9)).astype(np.float32))
        f.create_dataset("metadata/algorithm", data=np.string_("SAC"))
        f["metadata"].attrs["env"] = "halfcheetah"


def check_layout(path, source):
    with h5py.File(path, "r") as f, h5py.File(source, "r") as s:
        n = s["observations"].shape[0]
        for key, dtype in D4RL_KEYS.items():
            check(f[key].dtype == dtype, f"{key}: dtype {f[key].dtype}, expected {dtype}")
            check(f[key].shape == s[key].shape, f"{key}: shape {f[key].shape} vs {s[key].shape}")
        for key in ("infos/qpos", "infos/qvel"):
            check(f[key].dtype == np.float32 and f[key].shape == s[key].shape, key)
        check(f["action_mask"].dtype == np.uint8 and f["action_mask"].shape == s["actions"].shape,
              f"action_mask: {f['action_mask'].dtype} {f['action_mask'].shape}")
        check(f["rewards"].shape == (n,), f"rewards: shape {f['rewards'].shape}")


def dcor_brute(x, y):
    def centred(v):
        d = np.abs(v[:, None] - v[None, :])
        return d - d.mean(0)[None, :] - d.mean(1)[:, None] + d.mean()
    a, b = centred(x.astype(np.float64)), centred(y.astype(np.float64))
    return np.sqrt(max(0.0, (a * b).mean() / np.sqrt((a * a).mean() * (b * b).mean())))


def main():
    args = parse_arguments()
    rng = np.random.default_rng(0)
    source = os.path.join(args.work, "d4rl.hdf5")
    write_d4rl_file(source, rng)

    # 1. h5py file -> corimp (rate 0: nothing dropped) -> h5py: every value identical.
    same = os.path.join(args.work, "same.hdf5")
    tool(args.bin, "corrupt_dataset", source, same, "--dim-list", "0", "--rate", "0", "--gzip", "1")
    check_layout(same, source)
    with h5py.File(same, "r") as f, h5py.File(source, "r") as s:
        for key in list(D4RL_KEYS) + ["infos/qpos", "infos/qvel"]:
            check(np.array_equal(f[key][()], s[key][()]), f"{key} changed in the round trip")
        check(f["action_mask"][()].min() == 1, "rate 0 dropped an entry")
        check(f["metadata"].attrs["env"] == "halfcheetah", dict(f["metadata"].attrs))
        check(f["metadata"].attrs["algorithm"] == "SAC", "metadata/algorithm dataset kept as attribute")
        spec = json.loads(f["metadata"].attrs["missing_spec"])
        check(spec["dims"] == [0] and spec["rate"] == 0, spec)

    # 2. The paper's protocol: mask and zeros where dropped, values kept elsewhere.
    corrupt = os.path.join(args.work, "corrupt.hdf5")
    tool(args.bin, "corrupt_dataset", source, corrupt, "--dims", "2", "--rate", "0.5", "--seed", "3")
    with h5py.File(corrupt, "r") as f, h5py.File(source, "r") as s:
        mask = f["action_mask"][()].astype(bool)
        truth = s["actions"][()]
        dims = json.loads(f["metadata"].attrs["missing_spec"])["dims"]
        check(len(dims) == 2, dims)
        missing_rows = ~mask[:, dims[0]]
        check(np.array_equal(missing_rows, ~mask[:, dims[1]]), "block pattern: chosen dims drop together")
        check(abs(missing_rows.mean() - 0.5) < 5 * np.sqrt(0.25 / len(mask)),
              f"{missing_rows.mean()} of the rows dropped at rate 0.5")
        check(np.all(f["actions"][()][~mask] == 0.0), "a dropped action is not 0")
        check(np.array_equal(f["actions"][()][mask], truth[mask]), "an observed action changed")

    # 3. Mean imputation and its RMSE against numpy.
    repaired = os.path.join(args.work, "mean.hdf5")
    report = os.path.join(args.work, "mean.json")
    tool(args.bin, "impute_dataset", corrupt, repaired, "--method", "mean", "--truth", source, "--json", report)
    with h5py.File(repaired, "r") as f, h5py.File(corrupt, "r") as c:
        actions = c["actions"][()]
        mask = c["action_mask"][()].astype(bool)
        means = np.array([actions[mask[:, j], j].astype(np.float64).mean() for j in range(actions.shape[1])])
        expected = np.where(mask, actions, means[None, :].astype(np.float32))
        check(np.allclose(f["actions"][()], expected, atol=1e-6), "mean fill differs from numpy")
        check(np.array_equal(f["action_mask"][()], c["action_mask"][()]), "the mask is kept")
        rmse = np.sqrt(np.mean((expected[~mask].astype(np.float64) - truth[~mask]) ** 2))
    with open(report) as r:
        reported = json.load(r)["results"][0]["rmse"]
    check(abs(reported - rmse) < 1e-6, f"rmse {reported} vs numpy {rmse}")

    # 4. corimp_ctx with sigma: action_std is float32 (N, A), 0 where observed, positive where filled,
    #    its calibration line agrees with numpy, and corrupt_dataset rewriting the file keeps it.
    sigma_file = os.path.join(args.work, "sigma.hdf5")
    sigma_json = os.path.join(args.work, "sigma.json")
    tool(args.bin, "impute_dataset", corrupt, sigma_file, "--method", "corimp_ctx", "--uncertainty", "gaussian",
         "--max-epochs", "3", "--truth", source, "--json", sigma_json, "--quiet")
    with h5py.File(sigma_file, "r") as f:
        std = f["action_std"][()]
        mask = f["action_mask"][()].astype(bool)
        filled = f["actions"][()]
        check(std.dtype == np.float32 and std.shape == mask.shape, (std.dtype, std.shape))
        check(np.all(std[mask] == 0.0) and np.all(std[~mask] > 0.0), "sigma: 0 where observed, > 0 where filled")
        within = np.mean(np.abs(filled[~mask].astype(np.float64) - truth[~mask]) <= std[~mask])
    with open(sigma_json) as r:
        calibration = json.load(r)["results"][0]["calibration"]
    check(abs(calibration["within_1std"] - within) < 1e-9, (calibration, within))
    rewritten = os.path.join(args.work, "sigma-rewritten.hdf5")
    tool(args.bin, "corrupt_dataset", sigma_file, rewritten, "--dim-list", "0", "--rate", "0", "--seed", "1")
    with h5py.File(rewritten, "r") as f:
        check(np.array_equal(f["action_std"][()], std), "corrupt_dataset keeps action_std")

    # 5. Distance correlation of complete rows against the O(n^2) definition.
    dcor_json = os.path.join(args.work, "dcor.json")
    tool(args.bin, "dcor_matrix", corrupt, "--max-rows", "800", "--json", dcor_json)
    with open(dcor_json) as d, h5py.File(corrupt, "r") as c:
        matrix = np.array(json.load(d)["dcor"])
        complete = c["action_mask"][()].min(axis=1) == 1
        rows = c["actions"][()][complete][:800]
        for i in range(rows.shape[1]):
            for j in range(i + 1, rows.shape[1]):
                check(abs(matrix[i, j] - dcor_brute(rows[:, i], rows[:, j])) < 1e-6, (i, j))
    print("h5py cross-check: all values identical, layout is D4RL's")


if __name__ == "__main__":
    main()
