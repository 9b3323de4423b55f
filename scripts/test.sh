#!/usr/bin/env bash
# The README's test command: installs dependencies, builds everything, runs every test with ctest (arguments go to
# ctest), then prints the slowest tests and the total; every test's time stays in BUILD_DIR/test-timings.txt.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
"$root/scripts/setup.sh"
mkdir -p "$build"
build_targets all tests
cd "$build"
started=$SECONDS
status=0
ctest --output-on-failure --timeout 600 "$@" || status=$?
# after a failed run too: the times say which test ran near its timeout
"$py" "$root/scripts/test_timings.py" "$build" --wall $((SECONDS - started))
exit "$status"
