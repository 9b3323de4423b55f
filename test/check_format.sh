#!/usr/bin/env bash
# Every C++ file of the package passes the house style (.clang-format at the root), so layout needs no review:
# run `clang-format -i` on a file that fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
format="$(command -v clang-format-14 || command -v clang-format || true)"
[ -n "$format" ] || { echo "check_format: clang-format is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
cd "$root"
mapfile -t files < <(find src include test bench \( -name '*.h' -o -name '*.cpp' \) | sort)
"$format" --dry-run --Werror "${files[@]}"
echo "check_format: ${#files[@]} files pass .clang-format ($("$format" --version))"
