#!/usr/bin/env python3
"""A real single-node Slurm for tests: slurmctld and slurmd of Debian's slurm-wlm, run as root with
every file they write (config, state, spool, pid and log files) under one folder DIR.

    /usr/bin/python3 test/slurm_cluster.py start DIR    # prints: export SLURM_CONF=DIR/slurm.conf
    /usr/bin/python3 test/slurm_cluster.py status DIR   # exit 0 while both daemons run and the node is up
    /usr/bin/python3 test/slurm_cluster.py stop DIR     # cancels its jobs, stops both daemons, waits

or, from python (standard library only):

    with SlurmCluster(dir) as cluster:
        subprocess.run(["sbatch", ...], env=cluster.env)

Ports: two free ones picked at random in 20000-29999 (away from Slurm's 6817/6818 and from the ephemeral
range), so two fixtures on one machine do not clash; each fixture has its own DIR.
Munge: the key /etc/munge/munge.key is made if missing (1024 random bytes, 0400, owned by munge) and
munged is started as user munge if `munge -n | unmunge` fails. munged is left running by `stop`, even if
this fixture started it: it is one daemon for the whole machine (socket /run/munge/munge.socket.2),
keeps no state in DIR, and another fixture or client may be using it.
Failing to start (node not idle within the timeout, a daemon gone) raises SlurmError (the CLI prints
the tails of both logs and exits 1): a test that needs Slurm fails rather than skips."""
import argparse
import json
import os
import pwd
import random
import shutil
import signal
import socket
import subprocess
import sys
import time

MUNGE_KEY = "/etc/munge/munge.key"
MUNGE_SOCKET_DIR = "/run/munge"
DAEMONS = ("slurmctld", "slurmd")


class SlurmError(RuntimeError):
    pass


def _munge_ok():
    try:
        encoded = subprocess.run(["munge", "-n"], capture_output=True, timeout=10)
        if encoded.returncode != 0:
            return False
        decoded = subprocess.run(["unmunge"], input=encoded.stdout, capture_output=True, timeout=10)
        return decoded.returncode == 0 and b"Success" in decoded.stdout
    except (OSError, subprocess.TimeoutExpired):
        return False


def ensure_munge():
    """Makes the munge key if missing and starts munged if it does not answer. Returns True if this
    call started munged."""
    for tool in ("munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"):
        if shutil.which(tool) is None and not os.path.exists(os.path.join("/usr/sbin", tool)):
            raise SlurmError(f"{tool} not found: install slurm-wlm and munge (scripts/setup.sh)")
    user = pwd.getpwnam("munge")
    if not os.path.exists(MUNGE_KEY):
        os.makedirs(os.path.dirname(MUNGE_KEY), mode=0o700, exist_ok=True)
        os.chown(os.path.dirname(MUNGE_KEY), user.pw_uid, user.pw_gid)
        fd = os.open(MUNGE_KEY, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o400)
        with os.fdopen(fd, "wb") as f:
            f.write(os.urandom(1024))
        os.chown(MUNGE_KEY, user.pw_uid, user.pw_gid)
        os.chmod(MUNGE_KEY, 0o400)
    if _munge_ok():
        return False
    os.makedirs(MUNGE_SOCKET_DIR, exist_ok=True)
    os.chown(MUNGE_SOCKET_DIR, user.pw_uid, user.pw_gid)
    os.chmod(MUNGE_SOCKET_DIR, 0o755)
    munged = shutil.which("munged") or "/usr/sbin/munged"
    # As its own user, as Debian's init script runs it; --force also starts it over a stale socket.
    started = subprocess.run(["runuser", "-u", "munge", "--", munged, "--force"], stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=30)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        if _munge_ok():
            return True
        time.sleep(0.2)
    log = _tail("/var/log/munge/munged.log")
    raise SlurmError(f"munged did not start (exit {started.returncode}): {started.stderr.strip()}\n{log}")


def _port_free(port):
    for family, address in ((socket.AF_INET, "0.0.0.0"), (socket.AF_INET6, "::")):
        try:
            with socket.socket(family, socket.SOCK_STREAM) as s:
                s.bind((address, port))
        except OSError as e:
            if family == socket.AF_INET6 and e.errno in (97, 99):  # no IPv6 here
                continue
            return False
    return True


def pick_ports(count=2, low=20000, high=30000):
    rng = random.SystemRandom()
    ports = []
    while len(ports) < count:
        port = rng.randrange(low, high)
        if port not in ports and _port_free(port):
            ports.append(port)
    return ports


def _alive(pid, name):
    """True if pid is a live process running `name` (a pid file may outlive its daemon)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            cmdline = f.read().split(b"\0")[0].decode(errors="replace")
    except OSError:
        return False
    state = stat[stat.rfind(")") + 2:].split()[0]
    return state != "Z" and os.path.basename(cmdline).startswith(name)


def _read_pid(path):
    try:
        with open(path) as f:
            return int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _tail(path, lines=25):
    try:
        with open(path, errors="replace") as f:
            text = f.read().splitlines()[-lines:]
    except OSError as e:
        return f"--- {path}: {e.strerror}"
    return f"--- last {len(text)} lines of {path}:\n" + "\n".join(text)


def _mem_total_mb():
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) // 1024
    raise SlurmError("no MemTotal in /proc/meminfo")


class SlurmCluster:
    """slurmctld + slurmd for one node (this machine) and one partition `local`, everything under
    `directory`. start() returns when sinfo shows the node idle; stop() cancels the cluster's jobs and
    stops both daemons. As a context manager it starts on entry and stops on exit. `env` is os.environ
    with SLURM_CONF pointing at this cluster's slurm.conf: pass it to sbatch, squeue, scancel, sinfo."""

    def __init__(self, directory, cpus=None, real_memory_mb=None, timeout=30.0, nice=0):
        self.dir = os.path.abspath(directory)
        self.conf = os.path.join(self.dir, "slurm.conf")
        self.node = socket.gethostname()
        self.cpus = cpus or os.cpu_count() or 1
        # Below the machine's memory: slurmd drains a node whose RealMemory exceeds what it finds.
        self.real_memory_mb = real_memory_mb or max(256, int(_mem_total_mb() * 0.8))
        self.timeout = timeout
        self.nice = nice  # slurmd's niceness; its tasks inherit it (PropagatePrioProcess=0)
        self.env = dict(os.environ, SLURM_CONF=self.conf)
        self.munged_started = False

    # ---- paths ----
    def path(self, *parts):
        return os.path.join(self.dir, *parts)

    def pid_file(self, daemon):
        return self.path(f"{daemon}.pid")

    def log_file(self, daemon):
        return self.path("log", f"{daemon}.log")

    def pids(self):
        """{daemon: pid or None} of the daemons now alive, by their pid files."""
        out = {}
        for daemon in DAEMONS:
            pid = _read_pid(self.pid_file(daemon))
            out[daemon] = pid if pid is not None and _alive(pid, daemon) else None
        return out

    def logs(self):
        return "\n".join(_tail(self.log_file(d)) for d in DAEMONS)

    # ---- config ----
    def write_conf(self, ctld_port, slurmd_port):
        d = self.path
        lines = [
            "# Written by test/slurm_cluster.py: a single-node cluster, every file under this folder.",
            "ClusterName=corimp",
            f"SlurmctldHost={self.node}",
            f"SlurmctldPort={ctld_port}",
            f"SlurmdPort={slurmd_port}",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            "SlurmUser=root",
            "SlurmdUser=root",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "MpiDefault=none",
            "ReturnToService=2",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            "MailProg=/bin/true",
            # Pending batch jobs are scheduled on the controller's next 1 s tick, not after the default 3 s:
            # a 4-task array on 2 CPUs takes ~2 s instead of ~4-6 s.
            "SchedulerParameters=batch_sched_delay=0",
            f"StateSaveLocation={d('state')}",
            f"SlurmdSpoolDir={d('spool')}",
            f"SlurmctldPidFile={self.pid_file('slurmctld')}",
            f"SlurmdPidFile={self.pid_file('slurmd')}",
            f"SlurmctldLogFile={self.log_file('slurmctld')}",
            f"SlurmdLogFile={self.log_file('slurmd')}",
            "SlurmctldDebug=info",
            "SlurmdDebug=info",
            f"NodeName={self.node} CPUs={self.cpus} RealMemory={self.real_memory_mb} State=UNKNOWN",
            "PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
        ]
        with open(self.conf, "w") as f:
            f.write("\n".join(lines) + "\n")

    # ---- lifecycle ----
    def start(self):
        running = [d for d, pid in self.pids().items() if pid]
        if running:
            raise SlurmError(f"{' and '.join(running)} already running for {self.dir}: stop it first")
        self.munged_started = ensure_munge()
        os.makedirs(self.dir, exist_ok=True)
        for sub in ("state", "spool"):  # a fresh cluster: no jobs of an earlier run come back
            shutil.rmtree(self.path(sub), ignore_errors=True)
            os.makedirs(self.path(sub))
        os.makedirs(self.path("log"), exist_ok=True)
        last_error = None
        for _ in range(3):  # a port taken between the pick and the bind: pick again
            for daemon in DAEMONS:
                for stale in (self.log_file(daemon), self.pid_file(daemon)):
                    if os.path.exists(stale):
                        os.remove(stale)
            ports = pick_ports(2)
            self.write_conf(*ports)
            with open(self.path("cluster.json"), "w") as f:
                json.dump({"conf": self.conf, "node": self.node, "slurmctld_port": ports[0],
                           "slurmd_port": ports[1], "munged_started": self.munged_started}, f, indent=1)
            try:
                self._start_daemons()
                return self
            except SlurmError as e:
                last_error = e
                busy = "Address already in use" in self.logs()
                self.stop()
                if not busy:
                    break
        raise last_error

    def _start_daemons(self):
        for daemon in DAEMONS:
            command = [shutil.which(daemon) or f"/usr/sbin/{daemon}", "-f", self.conf]
            if daemon == "slurmd" and self.nice:
                command = ["nice", "-n", str(self.nice)] + command
            with open(self.path("log", f"{daemon}.stderr"), "w") as err:
                # They daemonise; no pipe of ours is left open in them.
                result = subprocess.run(command, env=self.env, stdin=subprocess.DEVNULL,
                                        stdout=err, stderr=err, timeout=60)
            if result.returncode != 0:
                raise SlurmError(f"{daemon} exited {result.returncode}: "
                                 f"{_tail(self.path('log', daemon + '.stderr'))}\n{self.logs()}")
        deadline = time.monotonic() + self.timeout
        state = ""
        while time.monotonic() < deadline:
            gone = [d for d, pid in self.pids().items() if pid is None]
            if gone and all(os.path.exists(self.pid_file(d)) for d in gone):
                raise SlurmError(f"{' and '.join(gone)} exited while starting\n{self.logs()}")
            state = self.node_state()
            if state.startswith("idle"):
                return
            time.sleep(0.25)
        raise SlurmError(f"node {self.node} not idle within {self.timeout:.0f} s (sinfo: '{state}')\n"
                         f"{self.logs()}")

    def node_state(self):
        """The node's state as sinfo prints it (idle, mixed, allocated, down*, ...), '' if none."""
        try:
            out = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], env=self.env, capture_output=True,
                                 text=True, timeout=15)
        except subprocess.TimeoutExpired:
            return ""
        return out.stdout.strip() if out.returncode == 0 else ""

    def stop(self, timeout=20.0):
        """Cancels every job of this cluster, then stops slurmd and slurmctld (SIGTERM, SIGKILL after
        `timeout`) and waits until they are gone. Harmless when nothing runs. munged stays."""
        pids = self.pids()
        if pids["slurmctld"] and os.path.exists(self.conf):
            subprocess.run(["scancel", "--full", "--partition=local"], env=self.env, capture_output=True,
                           timeout=15)
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and self._jobs_left():
                time.sleep(0.25)
        for daemon in ("slurmd", "slurmctld"):
            pid = pids[daemon]
            if pid is None:
                continue
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
            deadline = time.monotonic() + timeout
            while _alive(pid, daemon) and time.monotonic() < deadline:
                time.sleep(0.1)
            if _alive(pid, daemon):
                os.kill(pid, signal.SIGKILL)
                while _alive(pid, daemon):
                    time.sleep(0.1)
        self._kill_stepds()

    def _jobs_left(self):
        out = subprocess.run(["squeue", "-h", "-o", "%i"], env=self.env, capture_output=True, text=True,
                             timeout=15)
        return out.returncode == 0 and out.stdout.strip() != ""

    def _kill_stepds(self):
        """slurmstepd processes outlive slurmd: end those whose sockets live in this cluster's spool."""
        spool = self.path("spool") + os.sep
        for entry in os.listdir("/proc"):
            if not entry.isdigit() or not _alive(int(entry), "slurmstepd"):
                continue
            try:
                fds = [os.readlink(f"/proc/{entry}/fd/{fd}") for fd in os.listdir(f"/proc/{entry}/fd")]
            except OSError:
                continue
            if any(target.startswith(spool) for target in fds):
                try:
                    os.kill(int(entry), signal.SIGKILL)
                except ProcessLookupError:
                    pass

    def status(self):
        pids = self.pids()
        return {"dir": self.dir, "conf": self.conf, **{f"{d}_pid": p for d, p in pids.items()},
                "node_state": self.node_state() if pids["slurmctld"] else ""}

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()
        return False


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=["start", "stop", "status"])
    parser.add_argument("dir")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for the node (start)")
    parser.add_argument("--nice", type=int, default=0, help="niceness of slurmd and so of its tasks")
    args = parser.parse_args()
    cluster = SlurmCluster(args.dir, timeout=args.timeout, nice=args.nice)
    if args.command == "start":
        try:
            cluster.start()
        except SlurmError as e:
            print(f"slurm_cluster: {e}", file=sys.stderr)
            return 1
        print(f"export SLURM_CONF={cluster.conf}")
        return 0
    if args.command == "stop":
        cluster.stop()
        return 0
    status = cluster.status()
    for key, value in status.items():
        print(f"{key}: {'' if value is None else value}")
    up = status["slurmctld_pid"] and status["slurmd_pid"] and status["node_state"].rstrip("*~#!%$@^-") in (
        "idle", "mixed", "allocated", "completing")
    return 0 if up else 1


if __name__ == "__main__":
    sys.exit(main())
