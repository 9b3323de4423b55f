#!/usr/bin/env bash
# The long live fault campaign (issue 18): imputer_node at 1 kHz for SECONDS (default 60) under every fault
# of test/ros/fault_campaign.test, on wall time and on sim time from `rosbag play --loop --clock` (the clock
# then jumps back every 4 s), each with the control path (node, clock, driver, scorer) under SCHED_FIFO 20 as
# a robot runs it, and under normal scheduling (what the machine's other load leaves it). Prints one table
# per run with the CPU and the load average, and keeps them as BUILD_DIR/fault_campaign/report-<clock>-<sched>
# .{md,json} (plus the raw record as CSV); report-array-<clock>-<sched> for group commands.
#   bench/fault_campaign.sh [BUILD_DIR] [SECONDS]
#   SEED=n another plan; CLOCKS="sim" or "wall"; SCHEDULING="realtime" or "normal"; QUEUE_SIZE=n imputer_node's
#   queue_size (default config/imputer.yaml's 4); INPUT_TYPES="float64 float64_multi_array" also (or only) the
#   commands as one Float64MultiArray group command per step (default float64: a Float64 per joint)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
seconds="${2:-60}"
work="$build/fault_campaign"
if [ ! -f "$work/clock.bag" ] || [ ! -f "$work/halfcheetah-expert_corimp_ctx.h5" ]; then
  "$root/scripts/make_fault_campaign_data.sh" "$build/bin" "$work" >"$work.log" 2>&1 || { cat "$work.log"; exit 1; }
fi
status=0
for input in ${INPUT_TYPES:-float64}; do
  tag=""
  [ "$input" = float64_multi_array ] && tag="array-"
  for clock in ${CLOCKS:-wall sim}; do
    for scheduling in ${SCHEDULING:-realtime normal}; do
      sim=false prefix=""
      [ "$clock" = sim ] && sim=true
      [ "$scheduling" = realtime ] && prefix="$root/test/ros/as_realtime.sh"
      report="$work/report-$tag$clock-$scheduling"
      rm -f "$report".* "$report"-*  # a run that fails must not show an earlier run's table
      "$build/devel/env.sh" /usr/bin/python3 /usr/bin/rostest --text "$root/test/ros/fault_campaign.test" \
        model_file:="$work/halfcheetah-expert_corimp_ctx.h5" dataset:="$work/campaign-rollout.hdf5" \
        clock_bag:="$work/clock.bag" sim_time:="$sim" seconds:="$seconds" seed:="${SEED:-0}" rt_prefix:="$prefix" \
        queue_size:="${QUEUE_SIZE:-4}" input_type:="$input" \
        time_limit:="$((seconds + 90))" report:="$report" >"$report.log" 2>&1 || status=1
      # rostest --text exits 0 whatever the test says ("overall test result is not accurate"): gtest's word counts
      grep -q '^\[  PASSED  \] 1 test' "$report.log" || status=1
      if [ -f "$report.md" ]; then cat "$report.md"; echo; fi
      grep -E "Failure|Which is|not real-time" -A2 "$report.log" | head -30 || true
    done
  done
done
exit "$status"
