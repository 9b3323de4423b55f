#!/usr/bin/env bash
# sim_demo.sh [SECONDS]: trains a CORIMP model on sim_node's scripted gait (once, cached in the build dir),
# then runs launch/sim_demo.launch for SECONDS (default 30) and prints repair_monitor's RMSE table:
# the repaired efforts against the dropper's truth, next to zero-fill and hold-last-value.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
seconds="${1:-30}"
work="$build/sim_demo"
BUILD_DIR="$build" "$root/scripts/build.sh" gait_dataset corrupt_dataset impute_dataset sim_node \
  channel_dropper_node imputer_node repair_monitor >/dev/null
if [ ! -f "$work/gait_corimp.h5" ]; then
  echo "sim_demo: training CORIMP on the scripted gait (offline tools, same model file the node loads)"
  "$root/scripts/make_gait_model.sh" "$build/bin" "$work" --hidden 256 --patience 15 --max-epochs 300
fi
echo "sim_demo: running sim -> dropper -> imputer -> monitor for $seconds s"
export ROS_IP="${ROS_IP:-127.0.0.1}"
# A private master port, so the demo never joins another roscore on this machine.
port=$((11400 + RANDOM % 500))
log="$work/sim_demo.log"
set +e
ROS_MASTER_URI="http://127.0.0.1:$port" timeout -s INT "$seconds" "$build/devel/env.sh" roslaunch -p "$port" corimp \
  sim_demo.launch model_file:="$work/gait_corimp.h5" monitor_output:="$work/monitor.json" \
  print_period:=$((seconds > 10 ? 10 : seconds)) >"$log" 2>&1
set -e
# The monitor prints a final table on shutdown: show the last one.
awk '/^repair_monitor: /{table=""} {if (/^repair_monitor: / || /^(joint|all|bthigh|bshin|bfoot|fthigh|fshin|ffoot) /) table=table $0 "\n"} END{printf "%s", table}' "$log"
echo "sim_demo: monitor JSON in $work/monitor.json, full log in $log"
