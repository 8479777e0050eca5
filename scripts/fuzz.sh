#!/usr/bin/env bash
# Build the libFuzzer targets (clang) and run each for a bounded time.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET]      (default 60)
#
# Environment: BUILD_DIR (default build/fuzz, the `fuzz` preset's directory), CXX
# (default clang++), FUZZ_TARGETS (default "fuzz_config fuzz_particles_csv").
# Seeds come from tests/fuzz/corpus_*; new inputs go to BUILD_DIR/corpus_* (not the
# repository); a crash leaves BUILD_DIR/artifacts/<target>/crash-* and makes the script
# exit 1. Reproduce one with: BUILD_DIR/tests/fuzz/<target> <crash file>.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v "${CXX:-clang++}" >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "ok installed"; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
secs=${1:-60}
build=${BUILD_DIR:-build/fuzz}
targets=${FUZZ_TARGETS:-"fuzz_config fuzz_particles_csv"}

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="${CXX:-clang++}" -DWETDEM_FUZZ=ON \
  -DWETDEM_BUILD_TESTS=OFF -DWETDEM_BUILD_BENCH=OFF -DWETDEM_OPENMP=OFF -DWETDEM_MPI=OFF -DWETDEM_SIMD=scalar >/dev/null
cmake --build "$build" --target $targets -j2

status=0
for t in $targets; do
  name=${t#fuzz_}
  seeds=tests/fuzz/corpus_$name
  dict=tests/fuzz/$([ "$name" = config ] && echo config || echo csv).dict
  work=$build/corpus_$name
  art=$build/artifacts/$t
  mkdir -p "$work" "$art"
  echo "== $t for $secs s (seeds $seeds, dictionary $dict)"
  log=$build/$t.log
  set +e
  "$build/tests/fuzz/$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
    -dict="$dict" -artifact_prefix="$art/" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  set -e
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+ *DONE" "$log" || true
  if [ $rc -ne 0 ] || ls "$art"/crash-* "$art"/leak-* "$art"/timeout-* "$art"/oom-* >/dev/null 2>&1; then
    echo "!! $t found a problem (exit $rc); see $log and $art"
    grep -E "ERROR|SUMMARY|runtime error|deadly signal|uncaught" "$log" | head -20 || true
    status=1
  else
    echo "   no crash"
  fi
done
exit $status
