#!/usr/bin/env bash
# Configures and builds corimp with plain CMake (catkin macros) into ${BUILD_DIR:-build}.
# Extra arguments are build targets (default: all).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
# catkin's and genmsg's scripts run with $py
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DPYTHON_EXECUTABLE="$py" -DPython3_EXECUTABLE="$py" >"$build.configure.log" 2>&1 \
  || { cat "$build.configure.log"; exit 1; }
jobs="$(nproc)"
if [ $# -eq 0 ]; then set -- all; fi
for target in "$@"; do
  cmake --build "$build" --target "$target" -- -j"$jobs"
done
