#!/usr/bin/env bash
# make_demo_model.sh BIN_DIR OUT_DIR ACTOR [extra impute_dataset flags]: trains the model the sim demo repairs
# with, through the offline tools, on a rollout of the actor sim_node runs: ACTOR "scripted" = its built-in gait
# (gait_dataset), or a policy file (make_dataset --quality expert with it: sampled actions, as sim_node's
# action_mode stochastic) -> corrupt_dataset (the dropper's spec: block on dims 3,4,5, rate 0.3) ->
# impute_dataset --method M --model-out OUT_DIR/<name>_<M>.h5, name = "gait" or the policy file's stem, M =
# DEMO_METHOD: corimp (default) or corimp_ctx, fitted on the context imputer_node builds from sim_node's
# joint_states (the env's observation) in DEMO_CONTEXT: state (default; imputer_node's context_mode causal) or
# transition (s, s'; context_mode delayed; the file is then <name>_corimp_ctx-transition.h5). DEMO_STEPS rows
# (default 20000). DEMO_CORRUPT: corrupt_dataset's missing
# flags (default the dropper's). HalfCheetah, as config/sim.yaml.
set -euo pipefail
bin="$1"; out="$2"; actor="$3"; shift 3
steps="${DEMO_STEPS:-20000}"
method="${DEMO_METHOD:-corimp}"
case "$method" in
  corimp) context=none; suffix="" ;;
  corimp_ctx)
    context="${DEMO_CONTEXT:-state}"
    case "$context" in
      state) suffix="" ;;
      transition) suffix="-transition" ;;
      *) echo "make_demo_model: DEMO_CONTEXT '$context' is not state or transition" >&2; exit 1 ;;
    esac ;;
  *) echo "make_demo_model: DEMO_METHOD '$method' is not corimp or corimp_ctx" >&2; exit 1 ;;
esac
mkdir -p "$out"
if [ "$actor" = scripted ]; then
  name=gait
  "$bin/gait_dataset" "$out/$name.hdf5" --steps "$steps" --seed 1 >/dev/null
else
  name="$(basename "$actor" .h5)"
  "$bin/make_dataset" "$out/$name.hdf5" --env halfcheetah --quality expert --expert-policy "$actor" --size "$steps" \
    --seed 1 >/dev/null
fi
# shellcheck disable=SC2086  # DEMO_CORRUPT is a list of flags
"$bin/corrupt_dataset" "$out/$name.hdf5" "$out/$name-missing.hdf5" ${DEMO_CORRUPT:---pattern block --dim-list 3,4,5 --rate 0.3} \
  --seed 0 >/dev/null
"$bin/impute_dataset" "$out/$name-missing.hdf5" "$out/$name-repaired.hdf5" --method "$method" --context "$context" \
  --truth "$out/$name.hdf5" --model-out "$out/${name}_$method$suffix.h5" "$@"
