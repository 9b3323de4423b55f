#!/usr/bin/env bash
# make_gait_model.sh BIN_DIR OUT_DIR [extra impute_dataset flags]: trains the model the sim demo repairs with,
# through the offline tools: gait_dataset (sim_node's scripted gait) -> corrupt_dataset (the dropper's spec:
# block on dims 3,4,5, rate 0.3) -> impute_dataset --method corimp --model-out OUT_DIR/gait_corimp.h5.
set -euo pipefail
bin="$1"; out="$2"; shift 2
steps="${GAIT_STEPS:-20000}"
mkdir -p "$out"
"$bin/gait_dataset" "$out/gait.hdf5" --steps "$steps" --seed 1 >/dev/null
"$bin/corrupt_dataset" "$out/gait.hdf5" "$out/gait-missing.hdf5" --pattern block --dim-list 3,4,5 --rate 0.3 \
  --seed 0 >/dev/null
"$bin/impute_dataset" "$out/gait-missing.hdf5" "$out/gait-repaired.hdf5" --method corimp --truth "$out/gait.hdf5" \
  --model-out "$out/gait_corimp.h5" "$@"
