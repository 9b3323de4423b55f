#!/usr/bin/env bash
# export_minari.sh ROOT [SIZE] [SEED]: our three envs' medium / medium-expert / expert datasets as Minari
# datasets, the ports of D4RL's -v2 MuJoCo locomotion data that Minari lacks (its issues #135, #318). Each is
# make_dataset's rollout of the committed policies (policies/: SIZE rows per policy, default 1000000 as D4RL;
# medium-expert holds both halves) converted by dataset_convert into ROOT/corimp/<env>/<quality>-v0, which
# minari.load_dataset("corimp/<env>/<quality>-v0") finds with MINARI_DATASETS_PATH=ROOT. Nothing is kept but the
# Minari datasets; one that already exists is left as it is (Minari never overwrites a dataset). BIN (default
# BUILD_DIR/bin, BUILD_DIR as for scripts/build.sh) names the tools.
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
if [ $# -lt 1 ] || [ $# -gt 3 ]; then
  echo "usage: scripts/export_minari.sh ROOT [SIZE (rows per policy, default 1000000)] [SEED (default 0)]" >&2
  exit 2
fi
minari_root="$1"; size="${2:-1000000}"; seed="${3:-0}"
bin="${BIN:-$build/bin}"
for tool in make_dataset dataset_convert; do
  [ -x "$bin/$tool" ] || { echo "export_minari: $bin/$tool not found; build first (scripts/build.sh) or set BIN" >&2; exit 1; }
done
mkdir -p "$minari_root"
scratch="$(mktemp -d "$minari_root/.export_minari.XXXXXX")"  # hidden: Minari's dataset listing skips it
trap 'rm -rf "$scratch"' EXIT
for env in halfcheetah hopper walker2d; do
  for quality in medium medium-expert expert; do
    id="corimp/$env/$quality-v0"
    if [ -e "$minari_root/$id" ]; then
      echo "export_minari: $minari_root/$id exists, kept"
      continue
    fi
    "$bin/make_dataset" --env "$env" --quality "$quality" --size "$size" --seed "$seed" --quiet \
      "$scratch/$env-$quality.hdf5" >/dev/null
    "$bin/dataset_convert" "$scratch/$env-$quality.hdf5" "$minari_root" --to minari --dataset-id "$id"
    rm -f "$scratch/$env-$quality.hdf5"
  done
done
echo "export_minari: 9 datasets in $minari_root (MINARI_DATASETS_PATH=$minari_root; ids corimp/<env>/<quality>-v0)"
