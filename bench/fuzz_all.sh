#!/usr/bin/env bash
# The long fuzz campaign: every target of fuzz_parsers for MINUTES each, from a fresh corpus of real
# files, one target per core. Failing inputs are kept in OUT/failures/<target>/ (each with a .why), those
# that crash or hang inside libhdf5 in OUT/failures/libhdf5/<target>/;
# copy the ones that reproduce into test/fuzz/regressions/<target>/ once fixed, so they stay fixed.
#   bench/fuzz_all.sh MINUTES [OUT]      (BUILD_DIR as for scripts/build.sh; needs the tools built)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
minutes="${1:?usage: bench/fuzz_all.sh MINUTES [OUT]}"
out="${2:-$root/runs/fuzz}"
bin="${BUILD_DIR:-$root/build}/bin"
[ -x "$bin/fuzz_parsers" ] || { echo "fuzz_all.sh: $bin/fuzz_parsers not built (scripts/build.sh all)" >&2; exit 1; }
mkdir -p "$out"
/usr/bin/python3 "$root/test/fuzz/make_corpus.py" --bin "$bin" --out "$out/corpus"
seconds=$((minutes * 60))
jobs="$(nproc)"
echo "fuzzing $("$bin/fuzz_parsers" list | wc -l) targets for $minutes min each, $jobs at a time ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))" >&2
"$bin/fuzz_parsers" list | xargs -P "$jobs" -I{} sh -c \
  "\"$bin/fuzz_parsers\" run --target {} --corpus \"$out/corpus/{}\" --seconds $seconds --seed \$(date +%s) \
     --failures \"$out/failures\" > \"$out/{}.tally\" 2> \"$out/{}.log\" || true"
printf "\n| target | inputs tried | accepted | rejected | failures (ours) | failures inside libhdf5 |\n|---|---|---|---|---|---|\n"
for tally in "$out"/*.tally; do
  read -r target inputs accepted rejected failures in_libhdf5 < "$tally"
  printf "| %s | %s | %s | %s | %s | %s |\n" "$target" "$inputs" "$accepted" "$rejected" "$failures" "$in_libhdf5"
done
if ls "$out"/failures/*/* >/dev/null 2>&1; then
  echo; echo "failing inputs, by reason:"
  find "$out/failures" -name "*.why" -exec cat {} + | sort | uniq -c | sort -rn | head -20
fi
