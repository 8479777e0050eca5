#!/usr/bin/env bash
# CI sanitizer step: build wetdem and its tests with AddressSanitizer + UndefinedBehaviorSanitizer
# (the `asan` preset's RelWithDebInfo, WETDEM_SANITIZE=ON) and run the unit, validation and
# regression tests except those labelled slow and a few long ones listed below. Any
# sanitizer report fails the step. On the 2-core CI machine without ccache: the build
# 932 s with Ninja and the AVX2 loop only, 1555 s with Make and both loops (the same targets).
#
#   scripts/ci_sanitize.sh            (BUILD_DIR=build/asan, JOBS=2, SIMD=avx512 or avx2 on x86-64)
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
# One SIMD pair loop on x86-64 besides the scalar reference (always built): AVX-512 where
# the CPU has it, else AVX2 (SIMD=auto builds both). Each kernels_*.cpp takes 11 to 15 min
# to compile under ASan on the 2-core CI machine (AVX2 662 s, AVX-512 876 s, measured with
# a timing compiler launcher); they are one template (contact/pair_loop.hpp) at 8 and 4
# lanes. Every whole run under ASan goes through that loop and SimdKernel.* checks it
# against the scalar one; the release pass runs both. Not AVX2 alone on an AVX-512 machine:
# a short shear cell took 141 s under ASan with it against 88-98 s with AVX-512.
simd=${SIMD:-}
if [ -z "$simd" ]; then
  case "$(uname -m)" in
    x86_64 | amd64) if grep -q avx512bw /proc/cpuinfo 2>/dev/null; then simd=avx512; else simd=avx2; fi ;;
    *) simd=auto ;;
  esac
fi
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
# Left to the release pass (ctest --preset release runs them all): tests that repeat, at
# length, code paths a smaller test already runs under ASan here. Each line: the test left
# out (its ASan time on the 2-core CI machine, two tests at a time), and the sibling that
# covers its paths.
#   Restart.LargeCellOfSeveralRowBlocks…   (≈ 10 min)  Restart.SeveralRowBlocksOnTwoThreads…
#   Determinism.ThreadsGiveBitIdentical…    (large cells) Restart.SeveralRowBlocksOnTwoThreads…
#   Determinism.ShearCellThreadsAndRepeat…  (216 s)  the same, and SimdKernel.*, Restart.Dissipation…
#   SweepRegression.SigkillOfTheSweep…      (231 s)  SweepRegression.ChangedConfigIsRerun…
#   SweepRegression.SigtermMidway…          (230 s)  the same (the sweep driver, its resume)
#   H5md.ResumedRunContinuesTheTrajectory…  (129 s)  H5md.TrajectoryHasTheLayout…, Restart.Dissipation…
#   Restart.DryShearCellKilledOrStopped…    (83 s)   Restart.DissipationSharesKilledOrStopped…
#   Restart.WetShearCellKilledOrStopped…    (73 s)   Restart.DissipationSharesKilledOrStopped…: the same
#       check (wet shear cell; SIGKILL, resume, SIGINT, resume; SIGKILL; SIGTERM) with
#       output.dissipation on and two threads, so a superset of its paths
#   Restart.ProfilesAreByteIdenticalOnTwo…  (66 s)   Restart.ProfileWindowsOfTheParticlesScenario… (the
#       same check_profiles: two threads, SIGKILL, resume, maps) and Extend.ProfilesPerAlphaBin…
#       (profiles.alpha and the maps resumed from a checkpoint), Fields.ShearCellAlphaProfiles…
# (The first .ci/run with all of them took 41 min; the target is ≈ 25.)
heavy='Restart.LargeCellOfSeveralRowBlocks|Determinism.ThreadsGiveBitIdenticalFinalState'
heavy+='|Determinism.ShearCellThreadsAndRepeat|SweepRegression.SigkillOfTheSweep|SweepRegression.SigtermMidway'
heavy+='|H5md.ResumedRunContinuesTheTrajectory|Restart.DryShearCellKilledOrStopped'
heavy+='|Restart.WetShearCellKilledOrStopped|Restart.ProfilesAreByteIdenticalOnTwoThreads'
status=0
ASAN_OPTIONS="$asan:detect_leaks=1" ctest --test-dir "$build" -L 'unit|validation|regression' -LE slow -E "Mpi|$heavy" \
  --output-on-failure -j"$jobs" --timeout 1800 || status=1
ASAN_OPTIONS="$asan:detect_leaks=0" ctest --test-dir "$build" -L 'unit|validation|regression' -LE slow -R 'Mpi' \
  --output-on-failure -j"$jobs" --timeout 1800 --no-tests=ignore || status=1
exit $status
