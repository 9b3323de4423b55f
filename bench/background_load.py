#!/usr/bin/env python3
"""How late a ROS-like node wakes up beside a long run, by how the run was lowered.

Probes in sessions of their own (as roslaunch starts every node), one per core, each a 1 kHz loop that works
--work ms and then sleeps 1 ms, record how late every wake-up is, while one GEMM loop per core (OpenBLAS, one
thread: a training's inner loop) runs:
- `none`: no load, the machine's own noise;
- `plain`: the load as an ordinary process in a session of its own (what a second terminal gives);
- `nice`: the load at nice 19 in the caller's session (what `nice -n 19 run_experiment` gives);
- `autogroup`: nice 19 in a session of its own whose autogroup is at nice 19 too,
  what `run_experiment --background` gives its steps;
- `idle`: that, and SCHED_IDLE (sched(7): "for running very low priority background jobs").
Prints a Markdown table, the modes --repeat times in turn: per mode, the wake-ups, the worst lateness, the 99.9th
percentile, how many were later than 20 ms (a ROS step at 50 Hz), and what the load got done (GEMMs per second, all
cores).

    /usr/bin/python3 bench/background_load.py --seconds 20 --repeat 3
"""
import argparse
import os
import platform
import subprocess
import sys
import time

MODES = ["none", "plain", "nice", "autogroup", "idle"]


def probe(seconds, work_ms):
    """Works `work_ms`, sleeps 1 ms, again; prints the lateness of every wake-up beyond the 1 ms, in ms."""
    late = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        busy_until = time.monotonic() + work_ms / 1000.0
        while time.monotonic() < busy_until:
            pass
        before = time.monotonic()
        time.sleep(0.001)
        late.append((time.monotonic() - before - 0.001) * 1000.0)
    print(" ".join(f"{x:.3f}" for x in late))


def gemm_loop(seconds):
    """One core's load; prints how many 256x256 float32 GEMMs it did."""
    import numpy as np
    a = np.random.default_rng(0).standard_normal((256, 256)).astype(np.float32)
    count = 0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        a = np.tanh(a @ a * 0.01)
        count += 1
    print(count)


def lowered(mode):
    """preexec_fn of a load process in `mode`."""
    def apply():
        if mode == "nice":
            os.nice(19)
            return
        os.setsid()
        if mode == "plain":
            return
        os.nice(19)
        with open("/proc/self/autogroup", "w") as f:
            f.write("19")
        if mode == "idle":
            os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    return apply


def run_mode(mode, args):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    me = [sys.executable, os.path.abspath(__file__)]
    loads = []
    if mode != "none":
        loads = [subprocess.Popen(me + ["--gemm", str(args.seconds + 2)], env=env, stdout=subprocess.PIPE, text=True,
                                  preexec_fn=lowered(mode)) for _ in range(args.cores)]
        time.sleep(1.0)  # the load is running before the probes start
    probes = [subprocess.Popen(me + ["--probe", str(args.seconds), "--work", str(args.work)], stdout=subprocess.PIPE,
                               text=True, start_new_session=True) for _ in range(args.cores)]
    late = sorted(float(x) for p in probes for x in p.communicate()[0].split())
    gemms = sum(int(p.communicate()[0]) for p in loads)
    return {"wakeups": len(late), "max": late[-1], "p999": late[int(0.999 * (len(late) - 1))],
            "over20": sum(1 for x in late if x > 20.0), "gemm_rate": gemms / (args.seconds + 2)}


def cpu_name():
    with open("/proc/cpuinfo") as f:
        info = f.read()
    name = next((line.split(":", 1)[1].strip() for line in info.splitlines() if line.startswith("model name")),
                platform.processor())
    return f"{name}, {'AVX-512' if 'avx512f' in info else 'AVX2 only'}, {os.cpu_count()} cores"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=30.0, help="probe time per mode")
    parser.add_argument("--cores", type=int, default=os.cpu_count(), help="load processes (default: one per core)")
    parser.add_argument("--repeat", type=int, default=1, help="times through the modes")
    parser.add_argument("--work", type=float, default=0.3, help="ms of work a probe does per wake-up")
    parser.add_argument("--probe", type=float, help=argparse.SUPPRESS)
    parser.add_argument("--gemm", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.probe:
        return probe(args.probe, args.work)
    if args.gemm:
        return gemm_loop(args.gemm)
    with open("/proc/sys/kernel/sched_autogroup_enabled") as f:
        autogroup = f.read().strip()
    print(f"{cpu_name()}; kernel {platform.release()}, sched_autogroup_enabled {autogroup}; "
          f"{args.seconds:g} s per mode; {args.cores} probes working {args.work:g} ms per 1 ms sleep, "
          f"{args.cores} GEMM loads\n")
    print("| load lowered by | round | wake-ups | worst late (ms) | 99.9% (ms) | later than 20 ms | load GEMM/s |")
    print("|---|---|---|---|---|---|---|")
    for round_ in range(1, args.repeat + 1):
        for mode in MODES:
            r = run_mode(mode, args)
            rate = f"{r['gemm_rate']:.0f}" if mode != "none" else "-"
            print(f"| {mode} | {round_} | {r['wakeups']} | {r['max']:.1f} | {r['p999']:.2f} | {r['over20']} | {rate} |",
                  flush=True)


if __name__ == "__main__":
    main()
