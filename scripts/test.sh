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
# A test labelled wall_clock judges how the machine kept time (a 1 kHz node's lost steps, a bag played at its own
# rate); a VM's stall can fail it once. When every failure is such a test, they run once more, and the second
# run's verdict stands; the first failures stay on record in BUILD_DIR/flaky-tests.txt.
if [ "$status" -ne 0 ] && [ -s Testing/Temporary/LastTestsFailed.log ]; then
  failed="$(cut -d: -f2- Testing/Temporary/LastTestsFailed.log)"
  wall_clock="$(ctest -N -L '^wall_clock$' -FA '.*' | sed -n 's/^ *Test *#[0-9]*: *//p')"
  others="$(grep -vxF -f <(printf '%s\n' "$wall_clock") <<<"$failed" || true)"
  if [ -z "$others" ]; then
    printf '%s\n' "$failed" >flaky-tests.txt
    echo "test.sh: only wall_clock tests failed ($(tr '\n' ' ' <<<"$failed")); running them once more" >&2
    status=0
    ctest --output-on-failure --timeout 600 --rerun-failed || status=$?
  fi
fi
exit "$status"
