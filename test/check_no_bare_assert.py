#!/usr/bin/env python3
"""No python file of the tests gives a verdict with a bare assert: python -O (PYTHONOPTIMIZE) strips it, and the
check would then pass whatever it saw. They use check_lib's check or Checklist. Also shows that it finds one."""
import ast
import glob
import os

from check_lib import check

HERE = os.path.dirname(os.path.abspath(__file__))


def bare_asserts(source, name):
    return [f"{name}:{node.lineno}" for node in ast.walk(ast.parse(source, name)) if isinstance(node, ast.Assert)]


def main():
    check(bare_asserts("assert 1 == 2\n", "probe"), "the check finds no assert in a probe that has one")
    paths = sorted(glob.glob(os.path.join(HERE, "**", "*.py"), recursive=True))
    found = []
    for path in paths:
        with open(path) as f:
            found += bare_asserts(f.read(), os.path.relpath(path, HERE))
    check(not found, f"bare assert, stripped by python -O: {', '.join(found)} (use check_lib.check)")
    print(f"{len(paths)} python files under test/: no bare assert")


if __name__ == "__main__":
    main()
