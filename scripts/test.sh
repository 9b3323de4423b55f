#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with ctest.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
"$root/scripts/setup.sh"
mkdir -p "$build"
build_targets all tests
cd "$build"
ctest --output-on-failure --timeout 600 "$@"
