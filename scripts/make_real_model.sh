#!/usr/bin/env bash
# make_real_model.sh BIN_DIR OUT_DIR REPLAY_BAG CONTEXT [corrupt_dataset missing flags...] -- [impute_dataset flags...]:
# fits the model (method REAL_METHOD, default corimp_ctx) that launch/real_replay.launch repairs REPLAY_BAG with, on the OTHER Franka Panda bags
# of ../shared/data/real (franka_panda_gpmpc_pih_*.bag, every one but REPLAY_BAG): bag_to_hdf5 (config
# CONVERTER_CONFIG, default config/converter_franka.yaml) ->
# corrupt_dataset with the replay's missing flags (the missing sets the model trains for) -> impute_dataset
# --method REAL_METHOD --context CONTEXT (state: context_mode causal; transition: delayed) --model-out
# OUT_DIR/model-REAL_METHOD-CONTEXT.h5. Also converts REPLAY_BAG (OUT_DIR/replay.hdf5), for the offline check of the same model.
# REAL_TRAIN_BAGS (paths, space-separated) fits on those bags instead of the other Franka bags.
# Writes into OUT_DIR only; the bags and everything made from them stay out of the repository.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
bin="$1"; out="$2"; replay="$(basename "$3")"; context="$4"; shift 4
corrupt=(); while [ $# -gt 0 ] && [ "$1" != -- ]; do corrupt+=("$1"); shift; done
[ $# -gt 0 ] && shift  # the --
bags_dir="$root/../shared/data/real"
config="${CONVERTER_CONFIG:-$root/config/converter_franka.yaml}"

case "$context" in state | transition) ;; *) echo "make_real_model: CONTEXT '$context' is not state or transition" >&2; exit 1 ;; esac
[ -f "$bags_dir/$replay" ] || { echo "make_real_model: no bag $bags_dir/$replay" >&2; exit 1; }
train=()
if [ -n "${REAL_TRAIN_BAGS:-}" ]; then
  read -r -a train <<<"$REAL_TRAIN_BAGS"  # the bags to fit on, named by the caller (a robot with one bag: itself)
else
  for bag in "$bags_dir"/franka_panda_gpmpc_pih_*.bag; do [ "$(basename "$bag")" = "$replay" ] || train+=("$bag"); done
fi
[ ${#train[@]} -gt 0 ] || { echo "make_real_model: no other Franka bag in $bags_dir to fit on" >&2; exit 1; }
mkdir -p "$out"
"$bin/bag_to_hdf5" "${train[@]}" -o "$out/train.hdf5" --config "$config" --quiet >/dev/null
"$bin/bag_to_hdf5" "$bags_dir/$replay" -o "$out/replay.hdf5" --config "$config" --quiet >/dev/null
"$bin/corrupt_dataset" "$out/train.hdf5" "$out/train-missing.hdf5" "${corrupt[@]}" >/dev/null
method="${REAL_METHOD:-corimp_ctx}"
# the torques stay in Nm: the imputers standardise them, and clamp only to limits the converter config gives
"$bin/impute_dataset" "$out/train-missing.hdf5" "$out/train-repaired-$method-$context.hdf5" --method "$method" \
  --context "$context" --truth "$out/train.hdf5" --model-out "$out/model-$method-$context.h5" --quiet "$@" \
  >"$out/fit-$method-$context.txt"
