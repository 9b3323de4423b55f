#!/usr/bin/env python3
"""The fuzz corpus replayed, in seconds: real files of every kind (test/fuzz/make_corpus.py) and every
input that ever failed (test/fuzz/regressions/<target>/, so fixed bugs stay fixed) run through each
parser target of fuzz_parsers, then a short seeded mutation run per target. Any crash, hang, allocation
beyond the cap, unclear error, NaN in an output or file left behind fails the test.
The long campaign is bench/fuzz_all.sh MINUTES."""
import os
import subprocess
import sys

from check_lib import check, parse_arguments

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "fuzz"))
from make_corpus import make_corpus  # noqa: E402

REGRESSIONS = os.path.join(HERE, "fuzz", "regressions")
MUTATIONS_PER_TARGET = 150


def fuzz(args, *flags):
    result = subprocess.run([os.path.join(args.bin, "fuzz_parsers"), *map(str, flags)], capture_output=True,
                            text=True, errors="replace", timeout=600)  # a failure's message may quote raw bytes
    return result.returncode, result.stdout + result.stderr


def main():
    args = parse_arguments()
    corpus = os.path.join(args.work, "corpus")
    make_corpus(args.bin, corpus)
    code, targets = fuzz(args, "list")
    check(code == 0, targets)
    failed = []
    for target in targets.split():
        inputs = [os.path.join(corpus, target)]
        if os.path.isdir(os.path.join(REGRESSIONS, target)):
            inputs.append(os.path.join(REGRESSIONS, target))
        code, output = fuzz(args, "replay", "--target", target, *inputs)
        print(output.strip())
        if code != 0:
            failed.append(f"replay {target}")
        code, output = fuzz(args, "run", "--target", target, "--corpus", inputs[0], "--inputs", MUTATIONS_PER_TARGET,
                            "--seed", 1)
        print(output.strip())
        if code != 0:
            failed.append(f"mutations {target}")
    check(not failed, f"failures in: {', '.join(failed)}")
    print("fuzz corpus, regressions and seeded mutations: ok")


if __name__ == "__main__":
    main()
