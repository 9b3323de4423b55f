#!/usr/bin/env python3
"""The fuzz corpus replayed, in seconds: real files of every kind (test/fuzz/make_corpus.py) and every
input that ever failed (test/fuzz/regressions/<target>/, so fixed bugs stay fixed) run through each
parser target of fuzz_parsers, then a short seeded mutation run per target. Any crash, hang, allocation
beyond the cap, unclear error, NaN in an output or file left behind fails the test.
The targets are those of the table in fuzz_targets.cpp (fuzzTargets()): fuzz_parsers must list exactly them,
each must have corpus files, and every folder of the corpus and of regressions/ must name one of them, so a
target left without inputs, or a renamed one whose regressions would no longer run, fails rather than passes.
The long campaign is bench/fuzz_all.sh MINUTES."""
import os
import re
import subprocess
import sys

from check_lib import check, parse_arguments

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "fuzz"))
from make_corpus import make_corpus  # noqa: E402

TARGET_TABLE = os.path.join(HERE, "fuzz", "fuzz_targets.cpp")
REGRESSIONS = os.path.join(HERE, "fuzz", "regressions")
MUTATIONS_PER_TARGET = 150


def fuzz(args, *flags):
    result = subprocess.run([os.path.join(args.bin, "fuzz_parsers"), *map(str, flags)], capture_output=True,
                            text=True, errors="replace", timeout=600)  # a failure's message may quote raw bytes
    return result.returncode, result.stdout + result.stderr


def declared_targets():
    """The names in fuzzTargets()'s table ({"name", ".ext", function}), in their order."""
    with open(TARGET_TABLE) as f:
        text = f.read()
    table = text[text.index("fuzzTargets() {"):]
    return re.findall(r'^\s*\{"(\w+)",', table[:table.index("};")], re.M)


def has_files(folder):
    return os.path.isdir(folder) and any(entry.is_file() for entry in os.scandir(folder))


def check_target_list(targets, corpus):
    declared = declared_targets()
    check(declared, f"no targets found in the fuzzTargets() table of {TARGET_TABLE}")
    check(targets == declared, f"fuzz_parsers lists {targets}, fuzz_targets.cpp declares {declared}")
    for folder in (corpus, REGRESSIONS):
        strays = sorted(set(os.listdir(folder)) - set(targets))
        check(not strays, f"{folder}: {strays} name no fuzz target")
    bare = [t for t in targets if not has_files(os.path.join(corpus, t))]
    check(not bare, f"no corpus files for {bare} (test/fuzz/make_corpus.py)")


def main():
    args = parse_arguments()
    corpus = os.path.join(args.work, "corpus")
    make_corpus(args.bin, corpus)
    code, listed = fuzz(args, "list")
    check(code == 0, listed)
    targets = listed.split()
    check_target_list(targets, corpus)
    print(f"{len(targets)} fuzz targets, each with a corpus: {', '.join(targets)}")
    failed = []
    for target in targets:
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
