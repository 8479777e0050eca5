#!/usr/bin/env bash
# CI sanitizer step: build wetdem and its tests with AddressSanitizer + UndefinedBehaviorSanitizer
# (the `asan` preset's RelWithDebInfo, WETDEM_SANITIZE=ON) and run the unit, validation and
# regression tests except those labelled slow. Any sanitizer report fails the step. Its
# time on 2 cores without ccache is in docs/reliability.md ("Sanitizers").
#
#   scripts/ci_sanitize.sh            (BUILD_DIR=build/asan, JOBS=2, SIMD=auto)
#
# abort_on_error: a sanitizer report aborts (SIGABRT) instead of exiting 1, which the
# tests could mistake for wetdem's own exit code 1 (a failed run). The tests start the
# instrumented wetdem binary as a child process; it inherits these options.
#
# Tests that start MPI ranks (names with "Mpi") run in a second pass without leak
# detection: Open MPI leaks by design at exit, from plugins it has unloaded by then (so
# no suppression file can name them). Everything else of ASan/UBSan stays on for them.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build/asan}
jobs=${JOBS:-2}

# Ninja where it is installed (scripts/install-deps.sh installs it) and the directory is new
# or already Ninja's: it compiles the upper layers' files while the long pair loops
# (src/contact/arch/kernels_*.cpp, minutes each under ASan) still compile; Make would wait
# for the whole wd_contact library first.
gen=()
if command -v ninja >/dev/null && { [ ! -f "$build/CMakeCache.txt" ] || grep -q "^CMAKE_GENERATOR:INTERNAL=Ninja$" "$build/CMakeCache.txt"; }; then
  gen=(-G Ninja)
fi
# Every SIMD pair loop this CPU's build has (SIMD=auto: AVX-512 and AVX2 on x86-64), so
# SimdKernel.* checks each against the scalar reference under the sanitizers; whole runs
# take the best one. Their files skip ASan's stack instrumentation (src/CMakeLists.txt).
simd=${SIMD:-auto}
cmake -S . -B "$build" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETDEM_SANITIZE=ON -DWETDEM_BUILD_BENCH=OFF \
  -DWETDEM_SIMD="$simd"
# Only what the sanitized tests run: the binary they start and the three fast test
# executables. Not the *_slow_tests (labelled slow, not run here), the man page (help2man
# on the instrumented binary) nor the benchmarks; the Python module is off with the
# sanitizer anyway (CMakeLists.txt). The release pass builds and runs all of them.
cmake --build "$build" -j"$jobs" --target wetdem unit_tests validation_tests regression_tests

# Not detect_stack_use_after_return: with -march=native on an AVX-512 machine GCC 12 keeps
# 64-byte-aligned locals, which ASan's fake stack does not align (a false SIGSEGV on a
# vmovdqa64 in CheckpointIO::load, seen here).
asan=${ASAN_OPTIONS:-abort_on_error=1:strict_string_checks=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:abort_on_error=1}
status=0
ASAN_OPTIONS="$asan:detect_leaks=1" ctest --test-dir "$build" -L 'unit|validation|regression' -LE slow -E 'Mpi' \
  --output-on-failure -j"$jobs" --timeout 1800 || status=1
ASAN_OPTIONS="$asan:detect_leaks=0" ctest --test-dir "$build" -L 'unit|validation|regression' -LE slow -R 'Mpi' \
  --output-on-failure -j"$jobs" --timeout 1800 --no-tests=ignore || status=1
exit $status
