#!/usr/bin/env bash
# sim_demo.sh [SECONDS]: trains a repair model on rollouts of sim_node's actor (once per actor and method, cached
# in the build dir), then runs launch/sim_demo.launch for SECONDS (default 30) and prints repair_monitor's RMSE
# table: the repaired efforts against the dropper's truth, next to zero-fill and hold-last-value.
# DEMO_POLICY: the actor, a policy file (default policies/halfcheetah-expert.h5, the committed SAC snapshot) or
# "scripted" (the built-in gait). DEMO_METHOD: corimp_ctx (default, corimp's own: it also sees the state, from
# joint_states) or corimp (the paper's). DEMO_CONTEXT_MODE (corimp_ctx): causal (default: the model sees the state
# s_t, published at once) or delayed (the transition (s_t, s_{t+1}), published one step late).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
seconds="${1:-30}"
policy="${DEMO_POLICY:-$root/policies/halfcheetah-expert.h5}"
method="${DEMO_METHOD:-corimp_ctx}"
mode="${DEMO_CONTEXT_MODE:-causal}"
context_topic=""
[ "$method" = corimp_ctx ] && context_topic=joint_states
case "$mode" in
  causal) context=state; suffix="" ;;
  delayed) context=transition; suffix="-transition" ;;
  *) echo "sim_demo: DEMO_CONTEXT_MODE '$mode' is not causal or delayed" >&2; exit 1 ;;
esac
[ "$method" = corimp_ctx ] || [ "$mode" = causal ] || { echo "sim_demo: context_mode delayed needs corimp_ctx" >&2; exit 1; }
build_targets gait_dataset make_dataset corrupt_dataset impute_dataset sim_node channel_dropper_node imputer_node \
  repair_monitor >/dev/null
if [ "$policy" = scripted ]; then
  work="$build/sim_demo/scripted"
  model="$work/gait_$method$suffix.h5"
else
  [ -f "$policy" ] || { echo "sim_demo: DEMO_POLICY '$policy' is not a file (a policy .h5 or 'scripted')" >&2; exit 1; }
  policy="$(cd "$(dirname "$policy")" && pwd)/$(basename "$policy")"
  # keyed by the policy's content, so a re-trained policy gets a new model
  work="$build/sim_demo/$(basename "$policy" .h5)-$(sha1sum <"$policy" | cut -c1-8)"
  model="$work/$(basename "$policy" .h5)_$method$suffix.h5"
fi
if [ ! -f "$model" ]; then
  echo "sim_demo: training $method on rollouts of $policy (offline tools, same model file the node loads)"
  DEMO_METHOD="$method" DEMO_CONTEXT="$context" "$root/scripts/make_demo_model.sh" "$build/bin" "$work" "$policy" --hidden 256 --patience 15 --max-epochs 300
fi
echo "sim_demo: running sim ($policy) -> dropper -> imputer ($method, context_mode $mode) -> monitor for $seconds s"
log="$work/$method$suffix-sim_demo.log"
rm -f "$work/$method$suffix-monitor.json"  # an earlier run's numbers are not this run's
roslaunch_private "$seconds" "$log" corimp sim_demo.launch model_file:="$model" policy:="$policy" \
  context_topic:="$context_topic" context_mode:="$mode" monitor_output:="$work/$method$suffix-monitor.json" \
  print_period:=$((seconds > 10 ? 10 : seconds))
# The monitor prints a final table on shutdown: show the last one.
awk '/^repair_monitor: /{table=""} {if (/^repair_monitor: / || /^(joint|all|bthigh|bshin|bfoot|fthigh|fshin|ffoot) /) table=table $0 "\n"} END{printf "%s", table}' "$log"
if grep -q "REQUIRED process .* has died" "$log"; then
  grep -m1 "FATAL" "$log" >&2 || true
  echo "sim_demo: a node of the chain died; full log in $log" >&2
  exit 1
fi
echo "sim_demo: monitor JSON in $work/$method$suffix-monitor.json, full log in $log"
