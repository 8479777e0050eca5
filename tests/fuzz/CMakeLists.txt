# libFuzzer targets for the two text parsers a user feeds wetdem: the TOML config (with
# --set overrides and the resolution of contradictions) and the particle CSV.
#
# Built only with -DWETDEM_FUZZ=ON and clang (the `fuzz` preset). In that build every
# layer is compiled instrumented for coverage (-fsanitize=fuzzer-no-link) and checked by
# AddressSanitizer + UndefinedBehaviorSanitizer (top-level CMakeLists.txt), with toml++
# header-only so that the TOML parser itself is instrumented too (src/CMakeLists.txt).
# The fuzzers link the layers up to sim: resolving a config asks the scenario registry.
# Run: scripts/fuzz.sh [seconds per target]
foreach(t fuzz_config fuzz_particles_csv)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE wd_sim)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
