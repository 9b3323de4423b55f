#!/usr/bin/env bash
# The long live fault campaign (issue 18): imputer_node at 1 kHz for SECONDS (default 60) under every fault
# of test/ros/fault_campaign.test, once on wall time and once on sim time from `rosbag play --loop --clock`
# (the clock then jumps back every 4 s). Prints one table per clock (fault | injected | output lost | NaN/inf
# published | p99 latency | RMSE repaired / zero-fill | recovered | what /diagnostics said) with the CPU and
# the load average, and keeps them as BUILD_DIR/fault_campaign/report-{wall,sim}.{md,json}.
#   bench/fault_campaign.sh [BUILD_DIR] [SECONDS]     (SEED=n picks another plan; CLOCKS="sim" one clock)
# A 1 kHz node shares the cores with whatever else runs: the load average printed with each table says how
# much, and latency and lost steps depend on it.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
seconds="${2:-60}"
work="$build/fault_campaign"
if [ ! -f "$work/clock.bag" ] || [ ! -f "$work/halfcheetah-expert_corimp_ctx.h5" ]; then
  "$root/scripts/make_fault_campaign_data.sh" "$build/bin" "$work" >"$work.log" 2>&1 || { cat "$work.log"; exit 1; }
fi
status=0
for clock in ${CLOCKS:-wall sim}; do
  sim=false
  [ "$clock" = sim ] && sim=true
  "$build/devel/env.sh" /usr/bin/python3 /usr/bin/rostest --text "$root/test/ros/fault_campaign.test" \
    model_file:="$work/halfcheetah-expert_corimp_ctx.h5" dataset:="$work/campaign-rollout.hdf5" \
    clock_bag:="$work/clock.bag" sim_time:="$sim" seconds:="$seconds" seed:="${SEED:-0}" \
    time_limit:="$((seconds + 90))" report:="$work/report-$clock" >"$work/rostest-$clock.log" 2>&1 || status=1
  if [ -f "$work/report-$clock.md" ]; then cat "$work/report-$clock.md"; echo; fi
  grep -E "Failure|FAILED|Expected|Which is|lost|recovered|named" "$work/rostest-$clock.log" | head -40 || true
done
exit "$status"
