#!/usr/bin/env bash
# Apply the tree's C++ style (.clang-format) to every C++ file git tracks, or with --check
# list the files it would change and exit 1 (the ctest Style.TreeIsFormatted runs that).
set -euo pipefail
cd "$(dirname "$0")/.."
CF=${CLANG_FORMAT:-$(command -v clang-format || command -v clang-format-14 || true)}
if [ -z "$CF" ]; then echo "clang-format not found (Debian: apt-get install clang-format)" >&2; exit 77; fi
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$CF" --dry-run --Werror "$f" >/dev/null 2>&1; then echo "not formatted: $f"; bad=1; fi
  done
  [ $bad = 0 ] && echo "all ${#files[@]} C++ files formatted"
  exit $bad
fi
"$CF" -i "${files[@]}"
