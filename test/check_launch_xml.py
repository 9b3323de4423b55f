#!/usr/bin/env python3
"""Every launch file and rostest file is XML that roslaunch can read: a `--` inside an XML comment (a flag named in
prose) makes the file unreadable, and roslaunch only says so when the file is launched. Also shows that it finds one."""
import glob
import os
import xml.dom.minidom
import xml.parsers.expat

from check_lib import check

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def xml_error(text, name):
    try:
        xml.dom.minidom.parseString(text)
    except xml.parsers.expat.ExpatError as e:
        return f"{name}: {e}"
    return ""


def main():
    check(xml_error("<launch><!-- fit with --time-view past --></launch>", "probe"),
          "the check finds no error in a probe with '--' inside a comment")
    paths = sorted(glob.glob(os.path.join(ROOT, "launch", "*.launch")) +
                   glob.glob(os.path.join(ROOT, "test", "ros", "*.test")))
    check(paths, "no launch or rostest files found")
    errors = []
    for path in paths:
        with open(path) as f:
            errors.append(xml_error(f.read(), os.path.relpath(path, ROOT)))
    errors = [e for e in errors if e]
    check(not errors, "not XML roslaunch can read: " + "; ".join(errors))
    print(f"{len(paths)} launch and rostest files: well-formed XML")


if __name__ == "__main__":
    main()
