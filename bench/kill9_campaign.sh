#!/usr/bin/env bash
# The long kill -9 campaign (issue 18): 20 SIGKILLs per tool (train_agent td3bc / iql / sac, impute_dataset
# corimp / corimp_ctx, make_dataset, bag_to_hdf5, run_experiment), half the moment a temporary file is open
# (inside a checkpoint or dataset write), half at random times, each followed by --resume or a re-run; then
# a full disk. Prints the table: tool, kills, kills inside a write, resumes, outputs valid, bit-identical.
#   bench/kill9_campaign.sh [BUILD_DIR] [KILLS]        (about 20-40 minutes on 2 busy cores)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
kills="${2:-20}"
exec /usr/bin/python3 "$root/test/check_kill9_resume.py" --bin "$build/bin" \
  --work "$build/kill9_campaign" --kills "$kills" --seed "${SEED:-1}"
