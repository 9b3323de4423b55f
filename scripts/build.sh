#!/usr/bin/env bash
# Configures and builds corimp with plain CMake (catkin macros) into ${BUILD_DIR:-build}.
# Extra arguments are build targets (default: all).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
# Debian's python must run catkin's and genmsg's scripts; a pyenv python3 earlier on PATH cannot.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 >"$build.configure.log" 2>&1 \
  || { cat "$build.configure.log"; exit 1; }
jobs="$(nproc)"
if [ $# -eq 0 ]; then set -- all; fi
for target in "$@"; do
  cmake --build "$build" --target "$target" -- -j"$jobs"
done
