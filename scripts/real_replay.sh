#!/usr/bin/env bash
# real_replay.sh [BAG]: a real robot live through the repair chain. Fits the models on the other Franka Panda bags
# (scripts/make_real_model.sh, cached in the build dir), then for each context mode plays BAG (default
# franka_panda_gpmpc_pih_1.bag of ../shared/data/real) under a private master through launch/real_replay.launch
# (rosbag play -> channel_dropper -> imputer_node -> repair_monitor) and prints, per dropped channel, the RMSE of
# the repaired torques against the truth (Nm, and as a share of the channel's std over the replay) next to
# zero-fill and hold-last (the channel's last observed value), and the same model's RMSE offline on the same bag.
# Environment: REPLAY_DIMS (0-based dims, default 1,3), REPLAY_PATTERN (block | entry | burst, default block),
# REPLAY_RATE (0.3), REPLAY_MEAN_BURST (burst: mean run in rows, 10), REPLAY_SEED (0), REPLAY_MODES ("causal
# delayed"), REPLAY_CAUSAL_METHOD (corimp_seq, fitted with --time-view past; or corimp_ctx), REPLAY_DELAYED_METHOD
# (corimp_seq, fitted with --time-view next_step; or corimp_ctx, the transition model), REPLAY_SEQUENCE_MODEL
# (corimp_seq's map: ridge, which carries to a bag it never saw, docs/results/real/held_out.md; or mlp), REPLAY_SIM_TIME (false; true plays the bag's clock under use_sim_time), REPLAY_JSON (the table as
# JSON; default in the work dir).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
bag="$(realpath -m "$root/../shared/data/real/$(basename "${1:-franka_panda_gpmpc_pih_1.bag}")")"
dims="${REPLAY_DIMS:-1,3}"
pattern="${REPLAY_PATTERN:-block}"
rate="${REPLAY_RATE:-0.3}"
burst="${REPLAY_MEAN_BURST:-10}"
seed="${REPLAY_SEED:-0}"
modes="${REPLAY_MODES:-causal delayed}"
sim_time="${REPLAY_SIM_TIME:-false}"
sequence_model="${REPLAY_SEQUENCE_MODEL:-ridge}"
[ -f "$bag" ] || { echo "real_replay: no bag $bag (the real bags live in ../shared/data/real)" >&2; exit 1; }
build_targets bag_to_hdf5 corrupt_dataset impute_dataset channel_dropper_node imputer_node repair_monitor >/dev/null
spec="$pattern-d${dims//,/_}-r$rate$([ "$pattern" != burst ] || echo "-b$burst")-s$seed"
work="$build/real_replay/$(basename "$bag" .bag)/$spec"
json="${REPLAY_JSON:-$work/real_replay.json}"
missing=(--pattern "$pattern" --dim-list "$dims" --rate "$rate" --mean-burst "$burst" --seed "$seed")
# the bag's length: the chain runs for it, plus rosbag play's delay and a second for the last rows
duration="$("$build/devel/env.sh" rosbag info --yaml --key duration "$bag")"
delay=2
seconds="$($py -c "import math; print(math.ceil($delay + $duration + 3))")"
results=()
for mode in $modes; do
  # corimp_seq reads the past (causal) or the past and the next step (delayed), its context the state at each step;
  # corimp_ctx in delayed mode sees the transition (s_t, s_{t+1})
  case "$mode" in
    causal) method="${REPLAY_CAUSAL_METHOD:-corimp_seq}" view=past ;;
    delayed) method="${REPLAY_DELAYED_METHOD:-corimp_seq}" view=next_step ;;
    *) echo "real_replay: mode '$mode' is not causal or delayed" >&2; exit 1 ;;
  esac
  fit=(--seed 0)
  context=state
  dir="$work/$mode"
  if [ "$method" = corimp_seq ]; then
    fit+=(--time-view "$view" --sequence-model "$sequence_model")
    dir="$work/$mode-$sequence_model"  # the cached model is the one asked for
  elif [ "$mode" = delayed ]; then
    context=transition
  fi
  model="$dir/model-$method-$context.h5"
  if [ ! -f "$model" ]; then
    echo "real_replay: fitting $method (context $context) on the other Franka bags into $dir"
    REAL_METHOD="$method" "$root/scripts/make_real_model.sh" "$build/bin" "$dir" "$bag" "$context" "${missing[@]}" \
      -- "${fit[@]}"
  fi
  # the same model offline on the same bag and mask: what the live chain should reproduce
  "$build/bin/corrupt_dataset" "$dir/replay.hdf5" "$dir/replay-missing.hdf5" "${missing[@]}" >/dev/null
  "$build/bin/impute_dataset" "$dir/replay-missing.hdf5" "$dir/replay-offline.hdf5" --model "$model" \
    --context "$context" --truth "$dir/replay.hdf5" --json "$dir/offline.json" --quiet >/dev/null
  echo "real_replay: $(basename "$bag") -> dropper ($spec) -> imputer ($method, context_mode $mode) -> monitor, $seconds s"
  log="$work/$mode.log"
  rm -f "$work/monitor-$mode.json"
  # the dropper's mask over as many steps as the offline rows: the same drops (a burst mask depends on its length)
  rows="$("$py" -c "import h5py, sys; print(h5py.File(sys.argv[1], 'r')['actions'].shape[0])" "$dir/replay.hdf5")"
  roslaunch_private "$seconds" "$log" corimp real_replay.launch bag:="$bag" model_file:="$model" context_mode:="$mode" \
    horizon:="$rows" \
    pattern:="$pattern" dim_list:="[$dims]" drop_rate:="$rate" mean_burst:="$burst" seed:="$seed" delay:="$delay" \
    sim_time:="$sim_time" monitor_output:="$work/monitor-$mode.json" print_period:="$seconds"
  if grep -q "REQUIRED process .* has died" "$log" || [ ! -f "$work/monitor-$mode.json" ]; then
    grep -m1 "FATAL" "$log" >&2 || true
    echo "real_replay: the chain failed; full log in $log" >&2
    exit 1
  fi
  results+=("$mode=$work/monitor-$mode.json=$dir/offline.json")
done
"$py" "$root/scripts/real_replay_table.py" --bag "$(basename "$bag")" --spec "$spec" --dims "$dims" \
  --out "$json" "${results[@]}"
echo "real_replay: JSON in $json, logs in $work"
