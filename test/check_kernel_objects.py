#!/usr/bin/env python3
"""The kernel-family objects (src/core/nn/kernels/*.o, each built with its own -m flags) must define no
weak or unique symbol: the linker keeps one copy of such a symbol (an inline function, a template) for
the whole program, and could keep the AVX-512 family's copy for the generic path, which would then die
with an illegal instruction on a CPU without AVX-512. Also shows the check catches such a symbol."""
import argparse
import pathlib
import subprocess
import sys

from check_lib import Checklist, empty_folder

MERGEABLE = set("WwVvu")  # nm: weak function / object, GNU unique


def mergeable_symbols(obj):
    out = subprocess.run(["nm", "-C", "--defined-only", str(obj)], capture_output=True, text=True, check=True).stdout
    found = []
    for line in out.splitlines():
        parts = line.split(maxsplit=2)
        if len(parts) == 3 and parts[1] in MERGEABLE:
            found.append(parts[2])
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--work", type=pathlib.Path, required=True)
    parser.add_argument("objects", nargs="+", help="object files ($<TARGET_OBJECTS> may pass them ;-joined)")
    args = parser.parse_args()
    args.objects = [pathlib.Path(p) for arg in args.objects for p in arg.split(";") if p]
    empty_folder(args.work)
    check = Checklist()

    # The check itself must see what it guards against: an inline function with external linkage.
    probe = args.work / "probe.cpp"
    probe.write_text("template <class T> T twice(T x) { return x + x; }\ntemplate float twice<float>(float);\n")
    subprocess.run(["g++", "-O3", "-mavx512f", "-c", str(probe), "-o", str(args.work / "probe.o")], check=True)
    check(mergeable_symbols(args.work / "probe.o"), "the check finds the probe's weak symbol (a template instance)")

    names = {obj.name for obj in args.objects}
    for family in ["generic.cpp.o", "avx2.cpp.o", "avx512.cpp.o"]:
        check(family in names, f"an object {family} among {sorted(names)}", show=False)
    for obj in args.objects:
        found = mergeable_symbols(obj)
        check(not found, f"{obj.name}: {len(found)} mergeable symbols" + (": " + "; ".join(found[:5]) if found else ""))
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
