"""What the python checks (test/check_*.py) share, so that each one says only what it checks:
- their command line (--bin: the built tools, --work: a scratch folder, emptied first);
- verdicts that PYTHONOPTIMIZE cannot strip (python -O drops a bare assert, and the check then passes whatever it
  saw): `check` fails at the first wrong one, a `Checklist` tries them all, prints each and fails at the end;
- running a tool with its exit code as a verdict, and a tool's refusal: a non-zero exit, one line on stderr naming
  the problem, no output file left behind."""
import argparse
import os
import shutil
import subprocess

PYTHON = "/usr/bin/python3"  # Debian's: h5py, rosbag and the scripts' modules are installed for it


class CheckFailed(Exception):
    """A verdict that did not hold, with what was seen."""


def check(condition, message):
    """Fails the check with `message` unless `condition` holds."""
    if not condition:
        raise CheckFailed(message)


class Checklist:
    """Verdicts that all run, each printed as ok or FAIL, for a check that shows every failure before it fails."""

    def __init__(self):
        self.count = 0
        self.failed = []

    def __call__(self, condition, message, show=True):
        """Records the verdict and prints it (a failure always, a success when `show`); returns it."""
        self.count += 1
        if not condition:
            self.failed.append(message)
        if show or not condition:
            print(("ok   " if condition else "FAIL ") + message)
        return bool(condition)

    def fail(self, message):
        """Records a verdict that failed."""
        self(False, message)

    def exit_code(self, passed="all checks passed"):
        """Prints `passed` or how many verdicts failed; the check's exit code."""
        print(f"{len(self.failed)} of {self.count} checks failed" if self.failed else passed)
        return 1 if self.failed else 0


def argument_parser(description=None):
    """The checks' command line; a check adds its own options to it."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True, help="the folder of the built tools")
    parser.add_argument("--work", required=True, help="a scratch folder, emptied first")
    return parser


def parse_arguments(parser=None, empty_work=True):
    """--bin and --work (and `parser`'s own options); the work folder made empty unless `empty_work` is False."""
    args = (parser or argument_parser()).parse_args()
    if empty_work:
        empty_folder(args.work)
    return args


def empty_folder(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)


def path_in(folder):
    """name(s) -> the path under `folder`."""
    return lambda *names: os.path.join(folder, *names)


def run(command, expect=0, **options):
    """Runs `command` (its words as str), output captured as text; its exit code must be `expect` (None: any)."""
    words = [str(word) for word in command]
    result = subprocess.run(words, capture_output=True, text=True, **options)
    where = " ".join([os.path.basename(words[0]), *words[1:]])
    check(expect is None or result.returncode == expect,
          f"{where}: exit {result.returncode}, expected {expect}\n{result.stdout}\n{result.stderr}")
    return result


def tool(bin_dir, name, *args, expect=0, **options):
    """The built tool `name` run with `args` (see run)."""
    return run([os.path.join(bin_dir, name), *args], expect, **options)


def refusal(result, fragment, where):
    """`result` is a refusal: a non-zero exit and one line on stderr that holds `fragment`; returns the line."""
    check(result.returncode != 0, f"{where}: exit 0, expected an error")
    lines = result.stderr.strip().splitlines()
    check(len(lines) == 1, f"{where}: expected one line on stderr, got {lines}")
    check(fragment in lines[0], f"{where}: '{fragment}' not in: {lines[0]}")
    return lines[0]


def expect_failure(bin_dir, fragment, name, *args, output=None):
    """The tool refuses (see refusal) and leaves no file named as `output` or starting so (its temporary files)."""
    where = " ".join(str(word) for word in (name, *args))
    line = refusal(tool(bin_dir, name, *args, expect=None), fragment, where)
    if output:
        folder, prefix = os.path.split(output)
        leftovers = [entry for entry in os.listdir(folder) if entry.startswith(prefix)]
        check(not leftovers, f"{where}: left {leftovers} behind")
    return line
