#!/usr/bin/python3
"""record_sim_dataset.py --env ENV --policy FILE --episodes N --seed S --out OUT.hdf5 [--bags-dir DIR]

A D4RL dataset that came through ROS: launch/record_sim.launch runs sim_node (the policy's sampled actions, as
D4RL collected) for N episodes as fast as it can, `rosbag record` records it, and bag_to_hdf5 converts the bag
with config/converter_sim_<ENV>.yaml. The result is row for row what `make_dataset --seed S` writes for the same
policy (sim_node seeds its resets and policy noise the same way): each episode is make_dataset's episode of the
same index. rosbag record drops messages when it falls behind (its incoming queues hold 100 messages, and on a
busy machine it falls behind): an episode that lost any is left out, so OUT holds the episodes recorded whole.

Each run has its own master on a free port (ROS_MASTER_URI private to it, logs in its work directory), so runs
do not meet each other or another roscore. If no episode was recorded whole, or a message came later than the
converter waits (max_delay), OUT is not written: one line on stderr, exit 1.
Needs sim_node and bag_to_hdf5 built (scripts/build.sh sim_node bag_to_hdf5); BUILD_DIR as for scripts/build.sh.
"""
import argparse
import json
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
ENVS = ("halfcheetah", "hopper", "walker2d")
OUTCOME_TOPIC = "sim/step_outcome"


class Failure(Exception):
    pass


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def converter_config(env):
    """the committed converter config of ENV and what the sim must publish for it: dt and the actuated joints"""
    import yaml  # Debian's python3-yaml
    path = ROOT / "config" / f"converter_sim_{env}.yaml"
    config = yaml.safe_load(path.read_text())
    return path, 1.0 / float(config["rate"]), config["actions"]["joints"]


def record(args, build, work, bag):
    """runs record_sim.launch until sim_node has published its last episode; returns wall seconds"""
    _, dt, joints = converter_config(args.env)
    command_topics = [f"sim/{joint}_effort_controller/command" for joint in joints]
    sim_config = work / "sim.yaml"
    sim_config.write_text(json.dumps({  # JSON is YAML: roslaunch's rosparam loads it
        "env": args.env, "policy": str(args.policy), "action_mode": "stochastic", "seed": args.seed,
        "steps": 0, "episodes": args.episodes,
        # the recorder must be there from the first step, get what is in flight after the last one, and
        # lose nothing in between however far it falls behind
        "wait_for_subscribers": 60.0, "linger": 3.0, "queue_size": 0,
        "joint_state_topic": "joint_states", "command_topics": command_topics, "outcome_topic": OUTCOME_TOPIC}))
    # what the converter reads (the commands' values are the efforts of the joint states)
    topics = f"/joint_states /{OUTCOME_TOPIC}"
    # sim_node ends the launch; the recorder's own limit (sim time) lies past the last episode's end
    duration = args.episodes * 1001 * dt + 60.0
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_LOG_DIR=str(work / "log"), ROS_HOME=str(work / "ros_home"))
    log_path = work / "record.log"
    started = time.monotonic()
    with open(log_path, "w") as log:
        launch = subprocess.Popen(
            [str(build / "devel" / "env.sh"), "roslaunch", "-p", str(port), "corimp", "record_sim.launch",
             f"bag:={bag}", f"duration:={duration:.3f}", f"topics:={topics}", f"sim_config:={sim_config}",
             f"real_time_factor:={args.real_time_factor}", f"sim_prefix:={args.sim_prefix}"], stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        try:
            launch.wait()
        except BaseException:
            os.killpg(launch.pid, signal.SIGINT)  # roslaunch stops its nodes and master on SIGINT
            launch.wait()
            raise
    seconds = time.monotonic() - started
    fatal = [line.strip() for line in log_path.read_text().splitlines() if "FATAL" in line or "ERROR" in line]
    if fatal:
        raise Failure(f"recording failed: {fatal[0]} (log: {log_path})")
    if not bag.exists():
        raise Failure(f"rosbag record wrote no closed bag {bag} (log: {log_path})")
    return seconds


def convert(args, build, bag, output, report_path):
    config, _, _ = converter_config(args.env)
    result = subprocess.run([str(build / "bin" / "bag_to_hdf5"), str(bag), "-o", str(output), "--config",
                             str(config), "--json", str(report_path), "--quiet"], capture_output=True, text=True)
    if result.returncode != 0:
        raise Failure("bag_to_hdf5: " + (result.stderr.strip().splitlines() or ["failed"])[-1])
    report = json.loads(report_path.read_text())
    # The converter keeps the episodes recorded whole (converter_sim_<env>.yaml: episodes.whole_only); a
    # message placed after its sample was taken would misplace data inside one, so none may be late.
    whole, discarded = report["episodes"], report["discarded_episodes"]
    if report["late_messages"]:
        raise Failure(f"{report['late_messages']} messages reached the recorder later than max_delay (bag: {bag})")
    if whole + discarded < args.episodes:
        raise Failure(f"the bag holds {whole + discarded} episodes instead of {args.episodes} (bag: {bag})")
    if whole == 0:
        raise Failure(f"no episode was recorded whole: rosbag record lost messages in all {discarded} (bag: {bag})")
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True, choices=ENVS)
    parser.add_argument("--policy", required=True, type=pathlib.Path, help="policy file (policies/<env>-medium.h5)")
    parser.add_argument("--episodes", required=True, type=int, help="episodes to run and record")
    parser.add_argument("--seed", type=int, default=0, help="seed of resets and policy noise (make_dataset's)")
    parser.add_argument("--out", required=True, type=pathlib.Path, help="dataset to write; appears only when complete")
    parser.add_argument("--bags-dir", type=pathlib.Path, help="keep the bag, sim config and logs here "
                                                                "(default: a temporary directory, removed)")
    parser.add_argument("--real-time-factor", type=float, default=0.0,
                        help="sim speed relative to wall time (default: 0 = as fast as possible). On a loaded "
                             "machine rosbag record falls behind at full speed and loses messages in most episodes "
                             "(measured with every core busy: hopper at 0 lost some in each of 3 episodes, at 1 "
                             "and 2 none in 250)")
    parser.add_argument("--sim-prefix", default="chrt --idle 0",
                        help="launch-prefix of sim_node (default: %(default)s, so that rosbag record, whose "
                             "incoming queues hold 100 messages, runs before the sim gets further ahead)")
    args = parser.parse_args()
    build = pathlib.Path(os.environ.get("BUILD_DIR", ROOT / "build")).resolve()
    work = None
    try:
        if args.episodes < 1:
            raise Failure(f"--episodes must be at least 1, got {args.episodes}")
        if not args.policy.is_file():
            raise Failure(f"--policy {args.policy} is not a file")
        args.policy = args.policy.resolve()
        for needed in (build / "devel" / "env.sh", build / "devel" / "lib" / "corimp" / "sim_node",
                       build / "bin" / "bag_to_hdf5"):
            if not needed.exists():
                raise Failure(f"{needed} is missing: build sim_node and bag_to_hdf5 first "
                              f"(BUILD_DIR={build} scripts/build.sh sim_node bag_to_hdf5)")
        if args.bags_dir:
            args.bags_dir.mkdir(parents=True, exist_ok=True)
            work = args.bags_dir.resolve()
        else:
            work = pathlib.Path(tempfile.mkdtemp(prefix="record_sim_dataset."))
        out = args.out.resolve()
        out.parent.mkdir(parents=True, exist_ok=True)
        bag = work / f"{args.env}-sim.bag"
        if bag.exists():
            bag.unlink()
        seconds = record(args, build, work, bag)
        partial = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        try:
            report = convert(args, build, bag, partial, work / "bag_to_hdf5.json")
            os.replace(partial, out)
        finally:
            partial.unlink(missing_ok=True)
        recorded = report["rows"] + report["discarded_rows"]
        print(f"record_sim_dataset: {out}: {report['rows']} rows, {report['episodes']} of {args.episodes} episodes of "
              f"{args.env} recorded whole ({report['discarded_episodes']} lost messages: {report['discarded_rows']} rows "
              f"left out); {args.policy.name}, seed {args.seed}; recorded in {seconds:.1f} s ({recorded / seconds:.0f} "
              f"steps/s, {report['rows'] / seconds:.0f} kept rows/s), converted in {report['seconds']:.1f} s; bag "
              f"{bag.stat().st_size / 2**20:.1f} MiB"
              + (f" in {work}" if args.bags_dir else ""))
    except Failure as failure:
        print(f"record_sim_dataset: {failure}", file=sys.stderr)
        # a temporary work directory the message points into (the log, the bag) stays for a look
        if work and not args.bags_dir and str(work) not in str(failure):
            shutil.rmtree(work, ignore_errors=True)
        return 1
    except KeyboardInterrupt:
        print("record_sim_dataset: interrupted; nothing written", file=sys.stderr)
        if work and not args.bags_dir:
            shutil.rmtree(work, ignore_errors=True)
        return 1
    if not args.bags_dir:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
