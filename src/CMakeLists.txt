# One library per layer of src/, linked in the layer order of ARCHITECTURE.md ("Layers"):
#   core  state  neighbor  contact  integrate  io  diag  scenario  sim  run  sweep  tools
# Each layer links the one below it (and so every lower one) and nothing above: a call
# from a lower layer into a higher one does not link, and configuring fails on an
# include that runs upwards (cmake/WetdemLayers.cmake names the file and the line).
include(${PROJECT_SOURCE_DIR}/cmake/WetdemLayers.cmake)
wetdem_check_layers(${CMAKE_CURRENT_SOURCE_DIR})

# core: header-only vocabulary (units, errors, RNG, hashes, timers, threads, buffers, SIMD)
add_library(wd_core INTERFACE)
target_include_directories(wd_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(wd_core INTERFACE WETDEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(wd_core INTERFACE fmt::fmt wetdem_flags)
if(WETDEM_OPENMP)
  target_link_libraries(wd_core INTERFACE OpenMP::OpenMP_CXX)
endif()

function(wetdem_layer name below)
  add_library(wd_${name} STATIC ${ARGN})
  target_link_libraries(wd_${name} PUBLIC wd_${below} PRIVATE wetdem_warnings)
  add_dependencies(wd_${name} wetdem_version)  # generated/wetdem_version.hpp is current
endfunction()

wetdem_layer(state core state/particles.cpp)
wetdem_layer(neighbor state neighbor/pair_list.cpp)
wetdem_layer(contact neighbor contact/force_pass.cpp contact/bridge_setup.cpp contact/contact_table.cpp
             contact/arch/kernels_scalar.cpp)
wetdem_layer(integrate contact integrate/velocity_verlet.cpp)
wetdem_layer(io integrate io/config_registry.cpp io/config_toml.cpp io/config_validate.cpp io/config_render.cpp
             io/files.cpp io/json.cpp io/particle_csv.cpp io/snapshot.cpp io/h5md.cpp io/gsd.cpp io/vti.cpp)
if(WETDEM_FUZZ)
  # toml++ header-only, so that the fuzzers see into (and instrument) the TOML parser itself;
  # the Debian package otherwise links its shared library
  get_target_property(_toml_inc tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(wd_io SYSTEM PUBLIC ${_toml_inc})
  target_compile_definitions(wd_io PUBLIC TOML_HEADER_ONLY=1)
  target_link_libraries(wd_io PUBLIC nlohmann_json::nlohmann_json)
else()
  target_link_libraries(wd_io PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
endif()
# HDF5 only for the H5MD trajectory writer (io/h5md.cpp; output.h5md)
if(WETDEM_HDF5)
  set_source_files_properties(io/h5md.cpp PROPERTIES COMPILE_DEFINITIONS WETDEM_HAVE_HDF5=1 INCLUDE_DIRECTORIES "${HDF5_C_INCLUDE_DIRS}")
  target_link_libraries(wd_io PRIVATE ${HDF5_C_LIBRARIES})
endif()
wetdem_layer(diag io diag/energy.cpp diag/d2min.cpp diag/cycle_stats.cpp diag/bridge_events.cpp
             diag/dissipation.cpp diag/coarse_kernel.cpp diag/profiles.cpp)
wetdem_layer(scenario diag scenario/scenario.cpp scenario/shear_cell.cpp scenario/shear_protocol.cpp
             scenario/shear_cell_scenario.cpp scenario/particle_file_scenario.cpp scenario/lees_edwards_scenario.cpp
             scenario/periodic_box.cpp scenario/packing_check.cpp)
wetdem_layer(sim scenario sim/sim_config.cpp sim/simulation.cpp sim/checkpoint.cpp sim/snapshot_frame.cpp)
wetdem_layer(run sim run/schema.cpp run/output_schemas.cpp run/summary.cpp run/signals.cpp run/progress.cpp
             run/resume.cpp run/run_files.cpp run/step_loop.cpp run/runner.cpp)
wetdem_layer(sweep run sweep/sweep.cpp sweep/sweep_plan.cpp sweep/run_state.cpp sweep/sweep_table.cpp
             sweep/executor.cpp sweep/mpi_session.cpp)
# MPI only for the sweep driver (sweep/mpi_session.cpp): C API, used from C++.
if(WETDEM_MPI)
  target_link_libraries(wd_sweep PUBLIC MPI::MPI_CXX)
  target_compile_definitions(wd_sweep PRIVATE WETDEM_HAVE_MPI=1)
endif()
wetdem_layer(tools sweep tools/tools.cpp)
# the installed scripts, relative to the prefix (the binary finds them from its own path)
# and the source tree (only this file: a path in every unit's flags would make each
# checkout's objects differ for the compiler cache)
set_source_files_properties(
  tools/tools.cpp PROPERTIES COMPILE_DEFINITIONS
  "WETDEM_INSTALL_PYTHON_DIR=\"${CMAKE_INSTALL_DATADIR}/wetdem/python\";WETDEM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")

# Everything, for the command, the tests and the benchmarks.
add_library(wetdem_core INTERFACE)
target_link_libraries(wetdem_core INTERFACE wd_tools)

# SIMD pair loops (CMake option WETDEM_SIMD): one translation unit per instruction set,
# compiled with that set's flags whatever the baseline; force_pass.cpp picks at run time.
set(_arch_x86 OFF)
set(_arch_arm OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64|i[3-6]86")
  set(_arch_x86 ON)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64|ARM64")
  set(_arch_arm ON)
endif()
set(_simd_sets "")
if(WETDEM_SIMD STREQUAL "auto")
  if(_arch_x86)
    set(_simd_sets avx512 avx2)
  elseif(_arch_arm)
    set(_simd_sets neon)
  endif()
elseif(NOT WETDEM_SIMD STREQUAL "scalar")
  if((WETDEM_SIMD MATCHES "avx" AND NOT _arch_x86) OR (WETDEM_SIMD STREQUAL "neon" AND NOT _arch_arm))
    message(FATAL_ERROR "WETDEM_SIMD = ${WETDEM_SIMD} does not match the target processor ${CMAKE_SYSTEM_PROCESSOR}")
  endif()
  set(_simd_sets ${WETDEM_SIMD})
endif()
# All pair loops: no SLP vectorisation of the one-pair code. GCC 12 turns the pair
# fx = fn nx − ft ny, fy = fn ny + ft nx into vfmaddsub (a fused multiply-add) even with
# -ffp-contract=off, which moves some forces by one ulp and breaks the bit-identity of the
# reference, remainder and SIMD loops (tests/unit/simd_kernel_test.cpp catches it).
set(_kernel_flags -fno-tree-slp-vectorize)
# Sanitizer builds (CI's asan step, RelWithDebInfo): line tables only for the pair loops.
# With full -g, GCC 12 runs out of its variable-tracking limit on each inlined loop
# variant and compiles them all a second time. And no redzones or scope poisoning for
# the SIMD loops' stack variables: each variant inlines thousands of short-lived locals
# (SIMD packs, the chunk of forces), and instrumenting them made a SIMD loop file most of
# the sanitizer build's time. Every load and store of the particle, pair and spill arrays
# is still checked; the reference loop (kernels_scalar.cpp) keeps the stack checks too,
# and SimdKernel.* holds every SIMD loop to its bits. Times: docs/reliability.md,
# "Sanitizers".
set(_simd_kernel_no_stack_asan "")
if(WETDEM_SANITIZE)
  list(APPEND _kernel_flags -g1)
  set(_simd_kernel_no_stack_asan -fno-sanitize-address-use-after-scope)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    list(APPEND _simd_kernel_no_stack_asan -mllvm -asan-stack=0)
  else()
    list(APPEND _simd_kernel_no_stack_asan --param=asan-stack=0)
  endif()
endif()
set_source_files_properties(contact/arch/kernels_scalar.cpp PROPERTIES COMPILE_OPTIONS "${_kernel_flags}")
set(_flags_avx512 -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl)
set(_flags_avx2 -mavx2 -mno-avx512f)
set(_flags_neon "")
foreach(set_name ${_simd_sets})
  target_sources(wd_contact PRIVATE contact/arch/kernels_${set_name}.cpp)
  set_source_files_properties(contact/arch/kernels_${set_name}.cpp PROPERTIES COMPILE_OPTIONS
                                                                     "${_kernel_flags};${_simd_kernel_no_stack_asan};${_flags_${set_name}}")
  string(TOUPPER ${set_name} _up)
  target_compile_definitions(wd_contact PRIVATE WETDEM_SIMD_${_up}=1)
endforeach()
message(STATUS "wetdem SIMD pair loops: ${_simd_sets} (WETDEM_SIMD=${WETDEM_SIMD}), scalar reference always")
if(NOT WETDEM_SIMD STREQUAL "scalar")
  target_compile_definitions(wd_core INTERFACE WETDEM_HAVE_XSIMD=1)
  # headers only: Debian 12's xsimd target names a library "xtl" that xsimd does not need
  target_include_directories(wd_core SYSTEM INTERFACE ${xsimd_INCLUDE_DIRS})
endif()
