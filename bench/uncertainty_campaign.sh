#!/usr/bin/env bash
# Issue 16's measurements: corimp_ctx with and without sigma and partial rows against the paper's CORIMP,
# on the same corrupted files: 3 envs x {medium, medium-expert} (50k rows), 2 dims dropped (block) at
# rates 0.5 and 0.9, plus on medium entry-wise drop-outs of every dim at rate 0.3 (where few rows are
# complete, and CORIMP, which needs dims that never drop, does not apply).
#   bench/uncertainty_campaign.sh [OUT] [LANES]       (BUILD_DIR as for scripts/build.sh)
#   then: /usr/bin/python3 bench/uncertainty_table.py OUT
# Re-running skips every output that exists. CORIMP is capped at 100 epochs (the paper stops on a
# patience of 35 only); corimp_ctx runs to its patience.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=../scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/../scripts/lib.sh"
bin="$build/bin"
out="${1:-$root/runs/uncertainty}"
lanes="${2:-2}"
mkdir -p "$out"/{data,corrupted,imputed}
echo "uncertainty_campaign: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), avx512f: $(grep -c avx512f /proc/cpuinfo), kernel: $("$bin/impute_dataset" --version | tr '\n' ' ')" | tee "$out/machine.txt"

# one dataset's whole chain, skipping what exists
chain() {
  local env=$1 quality=$2
  local data="$out/data/$env-$quality.hdf5"
  local size=50000
  [ "$quality" = medium-expert ] && size=25000
  [ -f "$data" ] || "$bin/make_dataset" "$data" --env "$env" --quality "$quality" --size $size --seed 0 --quiet >/dev/null
  local cases=("block 2 0.5" "block 2 0.9")
  [ "$quality" = medium ] && cases+=("entry all 0.3")
  for case in "${cases[@]}"; do
    set -- $case
    local pattern=$1 dims=$2 rate=$3 name="$env-$quality-$1-$2-$3"
    local corrupted="$out/corrupted/$name.hdf5"
    local dimflags=(--dims "$dims")
    [ "$dims" = all ] && dimflags=(--dims "$("$py" -c "import h5py; print(h5py.File('$data')['actions'].shape[1])")")
    [ -f "$corrupted" ] || "$bin/corrupt_dataset" "$data" "$corrupted" "${dimflags[@]}" --rate "$rate" --pattern "$pattern" --seed 0 >/dev/null
    fit "$name" "$corrupted" "$data" corimp --method corimp --max-epochs 100
    # corimp_ctx without sigma has the same mean bit for bit (its variance network trains after it):
    # ctx_sigma's RMSE is its RMSE too
    fit "$name" "$corrupted" "$data" ctx_sigma --method corimp_ctx --uncertainty gaussian
    fit "$name" "$corrupted" "$data" ctx_sigma_partial --method corimp_ctx --uncertainty gaussian --partial-rows
  done
}

fit() {
  local name=$1 corrupted=$2 truth=$3 variant=$4
  shift 4
  local json="$out/imputed/$name-$variant.json"
  [ -f "$json" ] && return 0
  echo "$(date +%T) $name $variant" >&2
  "$bin/impute_dataset" "$corrupted" "$out/imputed/$name-$variant.hdf5" --truth "$truth" --context transition \
    --quiet --json "$json.tmp" "$@" >"$out/imputed/$name-$variant.txt"
  mv "$json.tmp" "$json"
  rm -f "$out/imputed/$name-$variant.hdf5"  # the numbers are what we keep
}

export -f chain fit
export out bin py
printf "%s\n" "halfcheetah medium" "hopper medium" "walker2d medium" "halfcheetah medium-expert" "hopper medium-expert" \
  "walker2d medium-expert" | xargs -P "$lanes" -L 1 bash -c 'chain "$0" "$1"'
echo "uncertainty_campaign: done; $py $root/bench/uncertainty_table.py $out" >&2
