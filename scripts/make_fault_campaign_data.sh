#!/usr/bin/env bash
# make_fault_campaign_data.sh BIN_DIR OUT_DIR: what the live fault campaign runs on, made by the offline tools.
# OUT_DIR/halfcheetah-expert_corimp_ctx.h5: corimp_ctx fitted (make_demo_model.sh) on the expert policy's
#   rollouts with every channel dropped at random (entry pattern on all six dims), so it has seen every
#   missing set the campaign makes; it repairs from the joint_states context as sim_node's.
# OUT_DIR/campaign-rollout.hdf5: another rollout of that policy (another seed), the efforts and states the
#   driver sends and the truth the repair is scored against.
# OUT_DIR/clock.bag: what `rosbag play --loop --clock` loops for sim time (4 s).
# FAULT_TRAIN_STEPS rows of training data (default 20000), at most FAULT_MAX_EPOCHS epochs (default 80).
set -euo pipefail
bin="$1"; out="$2"
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
policy="$root/policies/halfcheetah-expert.h5"
mkdir -p "$out"
DEMO_METHOD=corimp_ctx DEMO_STEPS="${FAULT_TRAIN_STEPS:-20000}" DEMO_CORRUPT="--pattern entry --dims 6 --rate 0.2" \
  "$root/scripts/make_demo_model.sh" "$bin" "$out" "$policy" --patience 15 --max-epochs "${FAULT_MAX_EPOCHS:-80}"
"$bin/make_dataset" "$out/campaign-rollout.hdf5" --env halfcheetah --quality expert --expert-policy "$policy" \
  --size 10000 --seed 7 --quiet >/dev/null
"$py" "$root/test/ros/make_clock_bag.py" "$out/clock.bag" --seconds 4
