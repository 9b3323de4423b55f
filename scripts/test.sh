#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh"
mkdir -p "$build"
BUILD_DIR="$build" "$root/scripts/build.sh" all tests
cd "$build"
ctest --output-on-failure --timeout 600 "$@"
