#!/usr/bin/env bash
# The long fuzz campaign: every target of fuzz_parsers for MINUTES each, from a fresh corpus of real
# files, one target per core (JOBS=N: N at a time, e.g. JOBS=1 on a shared machine). Failing inputs are
# kept in OUT/failures/<target>/ (each with a .why), those that crash or hang inside libhdf5 in
# OUT/failures/libhdf5/<target>/; copy the ones that reproduce into test/fuzz/regressions/<target>/ once
# fixed, so they stay fixed.
#   [JOBS=N] bench/fuzz_all.sh MINUTES [OUT]      (BUILD_DIR as for scripts/build.sh; needs the tools built)
set -euo pipefail
# shellcheck source-path=SCRIPTDIR source=../scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/../scripts/lib.sh"
minutes="${1:?usage: bench/fuzz_all.sh MINUTES [OUT]}"
out="${2:-$root/runs/fuzz}"
bin="$build/bin"
[ -x "$bin/fuzz_parsers" ] || { echo "fuzz_all.sh: $bin/fuzz_parsers not built (scripts/build.sh all)" >&2; exit 1; }
mkdir -p "$out"
"$py" "$root/test/fuzz/make_corpus.py" --bin "$bin" --out "$out/corpus"
seconds=$((minutes * 60))
jobs="${JOBS:-$(nproc)}"
# what the numbers ran on: the inputs a target gets through depend on the CPU and on what else runs
machine="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), avx512f on $(grep -c avx512f /proc/cpuinfo)"
machine+=" of $(nproc) cpus"
# the 1-minute load average once a minute while it runs (the campaign's own jobs included)
(while :; do cut -d' ' -f1 /proc/loadavg; sleep 60; done) > "$out/load.txt" &
load_sampler=$!
echo "fuzzing $("$bin/fuzz_parsers" list | wc -l) targets for $minutes min each, $jobs at a time ($machine)" >&2
"$bin/fuzz_parsers" list | xargs -P "$jobs" -I{} sh -c \
  "\"$bin/fuzz_parsers\" run --target {} --corpus \"$out/corpus/{}\" --seconds $seconds --seed \$(date +%s) \
     --failures \"$out/failures\" > \"$out/{}.tally\" 2> \"$out/{}.log\" || true"
printf "\n| target | inputs tried | accepted | rejected | failures (ours) | failures inside libhdf5 |\n|---|---|---|---|---|---|\n"
for tally in "$out"/*.tally; do
  read -r target inputs accepted rejected failures in_libhdf5 < "$tally"
  printf "| %s | %s | %s | %s | %s | %s |\n" "$target" "$inputs" "$accepted" "$rejected" "$failures" "$in_libhdf5"
done
kill "$load_sampler"
load="$(awk '{ sum += $1; if ($1 > max) max = $1 } END { printf "mean %.2f, max %.2f", sum / NR, max }' "$out/load.txt")"
echo; echo "$jobs at a time on $machine; 1-minute load average $load (out of $(nproc) cpus)"
if ls "$out"/failures/*/* >/dev/null 2>&1; then
  echo; echo "failing inputs, by reason:"
  find "$out/failures" -name "*.why" -exec cat {} + | sort | uniq -c | sort -rn | head -20
fi
