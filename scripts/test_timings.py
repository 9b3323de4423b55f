#!/usr/bin/python3
"""test_timings.py BUILD_DIR [--wall SECONDS] [--slowest N]: the time of every test of ctest's last run (read from
BUILD_DIR/Testing/Temporary/LastTest.log, which the next run overwrites) kept in BUILD_DIR/test-timings.txt, slowest
first, and a summary printed: the N slowest tests and the total. CTestCostData.txt beside it holds running averages
over runs (ctest's scheduling costs), not this run's times. No verdicts: ctest prints those (the log calls a skipped
test passed)."""
import argparse
import os
import re
import sys

TEST = re.compile(r"^\d+/\d+ Test: (.+)$")
TIME = re.compile(r"^Test time =\s*([0-9.]+) sec$")


def read_timings(log):
    """[(seconds, test)] of the log's tests, slowest first; a test's own output (which may hold any line) is passed
    over."""
    timings, test, in_output = [], None, False
    for line in log.splitlines():
        if in_output:
            in_output = line != "<end of output>"
        elif line == "Output:":
            in_output = True
        elif TEST.match(line):
            test = TEST.match(line).group(1)
        elif TIME.match(line) and test is not None:
            timings.append((float(TIME.match(line).group(1)), test))
            test = None
    return sorted(timings, key=lambda entry: -entry[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("build")
    parser.add_argument("--wall", type=float, help="ctest's wall time, seconds")
    parser.add_argument("--slowest", type=int, default=10)
    args = parser.parse_args()
    log_path = os.path.join(args.build, "Testing", "Temporary", "LastTest.log")
    try:
        with open(log_path, errors="replace") as f:
            timings = read_timings(f.read())
    except OSError as e:
        sys.exit(f"test_timings: {log_path}: {e.strerror}")
    total = sum(seconds for seconds, _ in timings)
    wall = f" in {args.wall:.0f} s of wall time" if args.wall is not None else ""
    summary = f"{len(timings)} tests, {total:.1f} s of test time{wall}"
    out = os.path.join(args.build, "test-timings.txt")
    with open(out, "w") as f:
        f.write(f"# ctest's last run: {summary}; seconds and test, slowest first\n")
        f.writelines(f"{seconds:9.2f}  {test}\n" for seconds, test in timings)
    print(f"test timings: {summary} (every test in {out})")
    for seconds, test in timings[:args.slowest]:
        print(f"{seconds:9.1f} s  {test}")


if __name__ == "__main__":
    main()
