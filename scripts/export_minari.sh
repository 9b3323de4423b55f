#!/usr/bin/env bash
# export_minari.sh ROOT [SIZE] [SEED]: our three envs' medium / medium-expert / expert datasets as Minari
# datasets, the ports of D4RL's -v2 MuJoCo locomotion data that Minari lacks (its issues #135, #318). Each is
# make_dataset's rollout of the committed policies (policies/: SIZE rows per policy, default 1000000 as D4RL;
# medium-expert holds both halves) converted by dataset_convert into ROOT/corimp/<env>/<quality>-v0, which
# minari.load_dataset("corimp/<env>/<quality>-v0") finds with MINARI_DATASETS_PATH=ROOT. Nothing is kept but the
# Minari datasets; one that already exists is left as it is (Minari never overwrites a dataset). BIN (default
# build/bin) names the tools.
set -euo pipefail
if [ $# -lt 1 ] || [ $# -gt 3 ]; then
  echo "usage: scripts/export_minari.sh ROOT [SIZE (rows per policy, default 1000000)] [SEED (default 0)]" >&2
  exit 2
fi
root="$1"; size="${2:-1000000}"; seed="${3:-0}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${BIN:-$here/build/bin}"
for tool in make_dataset dataset_convert; do
  [ -x "$bin/$tool" ] || { echo "export_minari: $bin/$tool not found; build first (scripts/build.sh) or set BIN" >&2; exit 1; }
done
mkdir -p "$root"
scratch="$(mktemp -d "$root/.export_minari.XXXXXX")"  # hidden: Minari's dataset listing skips it
trap 'rm -rf "$scratch"' EXIT
for env in halfcheetah hopper walker2d; do
  for quality in medium medium-expert expert; do
    id="corimp/$env/$quality-v0"
    if [ -e "$root/$id" ]; then
      echo "export_minari: $root/$id exists, kept"
      continue
    fi
    "$bin/make_dataset" --env "$env" --quality "$quality" --size "$size" --seed "$seed" --quiet \
      "$scratch/$env-$quality.hdf5" >/dev/null
    "$bin/dataset_convert" "$scratch/$env-$quality.hdf5" "$root" --to minari --dataset-id "$id"
    rm -f "$scratch/$env-$quality.hdf5"
  done
done
echo "export_minari: 9 datasets in $root (MINARI_DATASETS_PATH=$root; ids corimp/<env>/<quality>-v0)"
