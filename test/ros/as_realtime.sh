#!/bin/sh
# as_realtime.sh CMD...: CMD under SCHED_FIFO 20, as a robot runs its control path, so the rest of the machine
# (the other tests, the other users) does not decide a 1 kHz node's numbers; or as it is where that is not
# permitted (no CAP_SYS_NICE; test_fault_campaign then only reports what depends on the load).
if chrt -f 20 true 2>/dev/null; then exec chrt -f 20 "$@"; fi
exec "$@"
