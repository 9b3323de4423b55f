#!/usr/bin/env python3
"""The README's promises about the tools' output files, each checked at the level a user meets it:
- Ctrl-C on make_dataset and on bag_to_hdf5 leaves no output (not even a temporary file);
- `--uncertainty gaussian` leaves corimp_ctx's repaired values bit for bit those without sigma, and adds action_std;
- a repair without sigma drops action_std, a tool that rewrites a file (corrupt_dataset) keeps it;
- `--missing-as` decides how a file without action_mask marks its gaps: without it a NaN is refused with a line
  naming the flag, with `nan` the NaNs become mask bits;
- the same bits for any thread count: impute_dataset's output files with 1 and 2 GEMM / OpenMP threads."""
import os
import signal
import subprocess
import time

import h5py
import numpy as np

from check_lib import check, expect_failure, parse_arguments, path_in, tool


def small_dataset(path, rows=2000, seed=0):
    """A hopper-shaped file whose third action follows the others and the state (so the learned imputers learn)."""
    rng = np.random.default_rng(seed)
    obs = rng.standard_normal((rows, 11)).astype(np.float32)
    actions = np.tanh(rng.standard_normal((rows, 3))).astype(np.float32)
    actions[:, 2] = np.tanh(actions[:, 0] - actions[:, 1] + 0.3 * obs[:, 5])
    timeouts = np.zeros(rows, bool)
    timeouts[499::500] = True
    with h5py.File(path, "w") as f:
        f["observations"] = obs
        f["next_observations"] = np.roll(obs, -1, axis=0)
        f["actions"] = actions
        f["rewards"] = rng.standard_normal(rows).astype(np.float32)
        f["terminals"] = np.zeros(rows, bool)
        f["timeouts"] = timeouts
    return path


def files_starting(folder, prefix):
    return [name for name in os.listdir(folder) if name.startswith(prefix)]


def ctrl_c_leaves_nothing(args, w):
    out = w("interrupted.hdf5")
    command = [os.path.join(args.bin, "make_dataset"), "--env", "hopper", "--quality", "medium", "--size", "5000000",
               "--seed", "0", out]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)  # rolling out (5M rows take minutes)
    if process.poll() is not None:  # (not a check() message: an f-string would wait for the process first)
        check(False, f"make_dataset ended before the Ctrl-C: {process.communicate()}")
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    check(process.returncode != 0, "make_dataset exited 0 after Ctrl-C")
    check(not files_starting(args.work, "interrupted.hdf5"), f"Ctrl-C left {files_starting(args.work, 'interrupted')}")
    print(f"Ctrl-C on make_dataset: exit {process.returncode}, no output: ok ({stderr.strip().splitlines()[-1]})")


def long_joint_state_bag(path, messages=60000):
    """A Franka-shaped joint_states log of `messages` steps at 29.4 Hz (33 min), written by ROS's own rosbag."""
    import genpy  # only here: the other checks need no ROS python
    import rosbag
    from sensor_msgs.msg import JointState
    state = JointState()
    state.name = [f"panda_joint{j}" for j in range(1, 8)]
    with rosbag.Bag(path, "w") as bag:
        for k in range(messages):
            stamp = genpy.Time(1000) + genpy.Duration.from_sec(k * 0.034)
            state.header.stamp = stamp
            state.position = [0.01 * (k % 100)] * 7
            state.velocity = [0.0] * 7
            state.effort = [float(k % 13)] * 7
            bag.write("/franka_state_controller/joint_states", state, stamp)
    return path


def ctrl_c_on_bag_to_hdf5_leaves_nothing(args, w):
    bag = long_joint_state_bag(w("long.bag"))
    out = w("interrupted-bag.hdf5")
    config = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config", "converter_franka.yaml")
    command = [os.path.join(args.bin, "bag_to_hdf5"), bag, "-o", out, "--config", config]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # the Ctrl-C once the conversion is writing (its temporary file is there), whatever the machine's speed
    deadline = time.time() + 30
    while not files_starting(args.work, "interrupted-bag") and process.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    if process.poll() is not None:  # (not a check() message: an f-string would wait for the process first)
        check(False, f"bag_to_hdf5 ended before the Ctrl-C: {process.communicate()}")
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    check(process.returncode != 0, "bag_to_hdf5 exited 0 after Ctrl-C")
    left = files_starting(args.work, "interrupted-bag")
    check(not left, f"Ctrl-C left {left}")
    print(f"Ctrl-C on bag_to_hdf5: exit {process.returncode}, no output: ok ({stderr.strip().splitlines()[-1]})")


def sigma_changes_no_value(args, w, corrupted):
    common = ["--method", "corimp_ctx", "--context-hidden", "32", "--max-epochs", "3", "--quiet", "--seed", "1"]
    tool(args.bin, "impute_dataset", corrupted, w("mean_only.hdf5"), *common)
    tool(args.bin, "impute_dataset", corrupted, w("with_sigma.hdf5"), *common, "--uncertainty", "gaussian")
    with h5py.File(w("mean_only.hdf5")) as plain, h5py.File(w("with_sigma.hdf5")) as sigma:
        check(np.array_equal(plain["actions"][:].view(np.uint32), sigma["actions"][:].view(np.uint32)),
              "--uncertainty gaussian changed a repaired value")
        check("action_std" not in plain and "action_std" in sigma, "action_std: not only with --uncertainty")
        missing = sigma["action_mask"][:] == 0
        std = sigma["action_std"][:]
        check((std[missing] > 0).all() and (std[~missing] == 0).all(), "action_std: > 0 exactly where filled")
    print("--uncertainty gaussian: the same values bit for bit, action_std > 0 exactly where filled: ok")

    tool(args.bin, "impute_dataset", w("with_sigma.hdf5"), w("mean_over_sigma.hdf5"), "--method", "mean", "--quiet")
    tool(args.bin, "corrupt_dataset", w("with_sigma.hdf5"), w("recorrupted.hdf5"), "--dims", "1", "--rate", "0.2",
         "--seed", "3")
    with h5py.File(w("mean_over_sigma.hdf5")) as dropped, h5py.File(w("recorrupted.hdf5")) as kept:
        check("action_std" not in dropped, "a repair without sigma kept action_std (it describes values now gone)")
        with h5py.File(w("with_sigma.hdf5")) as source:
            check(np.array_equal(kept["action_std"][:], source["action_std"][:]), "corrupt_dataset changed action_std")
    print("a repair without sigma drops action_std; corrupt_dataset keeps it: ok")


def missing_as_through_a_tool(args, w):
    path = small_dataset(w("nan_gaps.hdf5"), seed=2)
    with h5py.File(path, "r+") as f:
        actions = f["actions"][:]
        actions[::7, 1] = np.nan
        del f["actions"]
        f["actions"] = actions
    expect_failure(args.bin, "--missing-as nan", "impute_dataset", path, w("refused.hdf5"), "--method", "mean",
                   output=w("refused.hdf5"))
    tool(args.bin, "impute_dataset", path, w("from_nan.hdf5"), "--method", "mean", "--missing-as", "nan", "--quiet")
    with h5py.File(w("from_nan.hdf5")) as f:
        mask = f["action_mask"][:]
        check((mask[::7, 1] == 0).all() and mask.sum() == mask.size - len(mask[::7]), "the NaNs are not the mask")
        check(np.isfinite(f["actions"][:]).all(), "a NaN reached the repaired file")
    print("--missing-as: a NaN is refused without it, becomes a mask bit with nan: ok")


def same_bits_for_any_thread_count(args, w, corrupted):
    outputs = {}
    for threads in ("1", "2"):
        env = {**os.environ, "OMP_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads}
        out = w(f"threads{threads}.hdf5")
        tool(args.bin, "impute_dataset", corrupted, out, "--method", "knn,corimp,corimp_ctx", "--hidden", "64",
             "--context-hidden", "32", "--max-epochs", "3", "--quiet", env=env)
        outputs[threads] = {method: open(f"{out[:-5]}-{method}.hdf5", "rb").read()
                            for method in ("knn", "corimp", "corimp_ctx")}
    for method in outputs["1"]:
        check(outputs["1"][method] == outputs["2"][method], f"{method}: 1 and 2 threads wrote different files")
    print("impute_dataset with 1 and 2 threads: the same bytes for knn, corimp and corimp_ctx: ok")


def main():
    args = parse_arguments()
    w = path_in(args.work)
    clean = small_dataset(w("clean.hdf5"))
    corrupted = w("corrupted.hdf5")
    tool(args.bin, "corrupt_dataset", clean, corrupted, "--dims", "1", "--rate", "0.4", "--pattern", "entry",
         "--seed", "0")
    ctrl_c_leaves_nothing(args, w)
    ctrl_c_on_bag_to_hdf5_leaves_nothing(args, w)
    sigma_changes_no_value(args, w, corrupted)
    missing_as_through_a_tool(args, w)
    same_bits_for_any_thread_count(args, w, corrupted)
    print("check_readme_promises: OK")


if __name__ == "__main__":
    main()
