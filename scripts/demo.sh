#!/usr/bin/env bash
# The README's demo command: installs dependencies, builds, then runs corimp's main job on data it makes
# itself — a HalfCheetah dataset rolled out in MuJoCo by the committed medium policy, two action channels
# dropped at rate 0.5 (the paper's protocol), repaired by every imputer, RMSE table printed — followed by
# the live ROS demo (sim -> channel dropper -> imputer_node -> monitor) with its RMSE table, and the smoke
# experiment (what the repair is worth to TD3+BC, scored in MuJoCo).
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
work="${DEMO_DIR:-$root/runs/demo}"
rows="${DEMO_ROWS:-100000}"
epochs="${DEMO_EPOCHS:-100}"  # CORIMP's epoch cap; the paper's other settings (2x1024, patience 35) stay
"$root/scripts/setup.sh"
mkdir -p "$build" "$work"
# Only what the demo runs (step 5's sim_demo.sh builds its nodes itself); the benches and test helpers
# belong to the test command.
build_targets make_dataset dataset_info corrupt_dataset dcor_matrix impute_dataset train_agent run_experiment
bin="$build/bin"

echo "== 1. a D4RL-style dataset from the medium SAC policy ($rows rows)"
"$bin/make_dataset" --env halfcheetah --quality medium --size "$rows" --seed 0 "$work/halfcheetah-medium.hdf5"
"$bin/dataset_info" "$work/halfcheetah-medium.hdf5"

echo "== 2. drop 2 action channels at rate 0.5 (block pattern, as in the paper)"
"$bin/corrupt_dataset" "$work/halfcheetah-medium.hdf5" "$work/corrupt.hdf5" --dims 2 --rate 0.5 --seed 1

echo "== 3. distance correlation between action dims (complete rows)"
"$bin/dcor_matrix" "$work/corrupt.hdf5" --csv "$work/dcor.csv"

echo "== 4. repair with every imputer, RMSE over the dropped entries (CORIMP capped at $epochs epochs)"
"$bin/impute_dataset" "$work/corrupt.hdf5" "$work/repaired.hdf5" --method all --truth "$work/halfcheetah-medium.hdf5" \
  --max-epochs "$epochs" --model-dir "$work/models" --json "$work/rmse.json"

echo "== 5. live repair on ROS: sim_node -> channel_dropper_node -> imputer_node -> repair_monitor (30 s)"
BUILD_DIR="$build" "$root/scripts/sim_demo.sh" 30
echo "== 6. what repair is worth to offline RL: the smoke experiment (oracle and CORIMP, TD3+BC, a few hundred updates)"
rm -rf "$work/experiment"
"$bin/run_experiment" --config "$root/config/experiment_smoke.yaml" --out "$work/experiment" --quiet
cut -d, -f3,11,12,15,17,21 "$work/experiment/results.csv" | tr , "\t"   # env, method, agent, status, rmse, score
echo "   the full grids: config/experiment_quick.yaml (one seed --seeds 0: about 1.5 h), config/experiment_paper.yaml (a cluster)"
echo "demo outputs in $work"
