cmake_minimum_required(VERSION 3.25)
project(wetdem VERSION 0.1.0 LANGUAGES CXX)

# wetdem: 2D DEM of sheared wet and dry granular packs.
# Dependencies come from Debian packages only and are found with find_package.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# -march=native binds the binary to this CPU's instruction set: for the build machine only.
# A package for other machines (cpack, scripts/ci_install.sh) is configured with
# -DWETDEM_NATIVE=OFF (preset "package"): the compiler's portable baseline, and the SIMD pair
# loops still picked at run time for the CPU the binary runs on (WETDEM_SIMD); cpack refuses
# a native build.
option(WETDEM_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(WETDEM_OPENMP "Use OpenMP threads" ON)
option(WETDEM_MPI "Build the MPI sweep driver" ON)
option(WETDEM_HDF5 "Write H5MD trajectories (output.h5md) when libhdf5-dev is found" ON)
option(WETDEM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(WETDEM_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(WETDEM_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(WETDEM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# The Python module `wetdem` (python/, pybind11): ON builds it when pybind11 and the
# Python development files are found (Debian: pybind11-dev, python3-dev), else skips it.
option(WETDEM_PYTHON "Build the Python module wetdem (pybind11) when pybind11 is found" ON)
# The interpreter the module is built for: Debian's python3 (the one python3-numpy,
# python3-pandas and python3-nbclient install into), not whatever python3 is first on PATH.
set(WETDEM_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "Python interpreter the wetdem module is built for")
# The SIMD pair loops to compile (src/contact/arch/): "auto" compiles every instruction set
# of the target architecture (x86-64: AVX-512 and AVX2; AArch64: NEON) and picks the best
# one the running CPU has, so one binary is fast on every x86-64 machine; "avx512", "avx2"
# or "neon" compile only that one (to measure each on one machine); "scalar" none.
set(WETDEM_SIMD "auto" CACHE STRING "SIMD pair loops: auto, avx512, avx2, neon or scalar")
set_property(CACHE WETDEM_SIMD PROPERTY STRINGS auto avx512 avx2 neon scalar)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
if(NOT WETDEM_SIMD MATCHES "^(auto|avx512|avx2|neon|scalar)$")
  message(FATAL_ERROR "WETDEM_SIMD = '${WETDEM_SIMD}': allowed auto, avx512, avx2, neon, scalar")
endif()
if(NOT WETDEM_SIMD STREQUAL "scalar")
  find_package(xsimd REQUIRED)  # Debian: libxsimd-dev
endif()
if(WETDEM_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(WETDEM_HDF5)
  # optional: the H5MD trajectory (output.h5md); Debian: libhdf5-dev. FindHDF5's C
  # component test-compiles C, so the C language is enabled for it (no C sources).
  enable_language(C)
  find_package(HDF5 COMPONENTS C)
  if(HDF5_FOUND)
    message(STATUS "HDF5 found (${HDF5_VERSION}): output.h5md writes H5MD trajectories")
  else()
    message(STATUS "HDF5 not found: building without output.h5md (apt install libhdf5-dev to get it)")
    set(WETDEM_HDF5 OFF)
  endif()
endif()
if(WETDEM_MPI)
  # The project enables only CXX, so ask for the CXX component: FindMPI's C component
  # needs the C language enabled and otherwise reports "MPI not found". The sweep uses
  # the C API (mpi.h) from C++; skip the deprecated C++ bindings.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    message(STATUS "MPI found (MPI ${MPI_CXX_VERSION}): building the MPI sweep driver")
  else()
    message(STATUS "MPI not found: building without the MPI sweep driver (apt install libopenmpi-dev to get it)")
    set(WETDEM_MPI OFF)
  endif()
endif()

if(WETDEM_PYTHON AND (WETDEM_FUZZ OR WETDEM_SANITIZE))
  # a sanitized extension cannot be loaded into an uninstrumented interpreter
  message(STATUS "Python module: not built in a sanitizer or fuzzing build")
  set(WETDEM_PYTHON OFF)
elseif(WETDEM_PYTHON)
  # FindPython (not pybind11's legacy FindPythonLibsNew) for exactly this interpreter, so
  # the extension's ABI tag (cpython-3XX) is that interpreter's.
  set(Python_EXECUTABLE "${WETDEM_PYTHON_EXECUTABLE}")
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    message(STATUS "Python module: building wetdem for ${Python_EXECUTABLE} (Python ${Python_VERSION}, pybind11 ${pybind11_VERSION})")
    # the core library is linked into a shared module: position-independent code, and no
    # semantic interposition so that it is compiled as the executables' default PIE is
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  else()
    if(NOT Python_FOUND)
      message(STATUS "Python module: not built (no Python development files for ${WETDEM_PYTHON_EXECUTABLE}; apt install python3-dev)")
    else()
      message(STATUS "Python module: not built (pybind11 not found; apt install pybind11-dev)")
    endif()
    set(WETDEM_PYTHON OFF)
  endif()
else()
  set(WETDEM_PYTHON OFF)
endif()

add_library(wetdem_warnings INTERFACE)
target_compile_options(wetdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

add_library(wetdem_flags INTERFACE)
if(WETDEM_NATIVE AND NOT WETDEM_FUZZ)
  target_compile_options(wetdem_flags INTERFACE -march=native)
endif()
# No -ffast-math: results must be bit-reproducible and IEEE (NaN checks must work).
target_compile_options(wetdem_flags INTERFACE $<$<CONFIG:Release>:-O3> -fno-math-errno -ffp-contract=off)
if(WETDEM_PYTHON AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(wetdem_flags INTERFACE -fno-semantic-interposition)
endif()
if(WETDEM_SANITIZE)
  target_compile_options(wetdem_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(wetdem_flags INTERFACE -fsanitize=address,undefined)
endif()
# The fuzzing build instruments every layer the parsers reach (the config resolution
# needs the scenario registry, so the fuzzers link wd_sim and all below it): coverage for
# libFuzzer plus ASan/UBSan. tests/fuzz/CMakeLists.txt adds the fuzzer's own runtime.
if(WETDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "WETDEM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ or the `fuzz` preset")
  endif()
  target_compile_options(wetdem_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                                                -fno-omit-frame-pointer)
  target_link_options(wetdem_flags INTERFACE -fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/WetdemVersion.cmake)
add_subdirectory(src)
add_subdirectory(apps/wetdem)
if(WETDEM_PYTHON)
  add_subdirectory(python)
endif()

if(WETDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WETDEM_BUILD_BENCH)
  find_package(benchmark)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
if(WETDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Install (cmake --install BUILD --prefix P): the binary, the Python scripts it launches
# (found from the binary's own path: P/share/wetdem/python), the examples and the docs, so
# that P/bin/wetdem run, plot and render work from anywhere. scripts/ci_install.sh tests it.
install(TARGETS wetdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY python/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wetdem/python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wetdem/examples)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md ARCHITECTURE.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The man page: made from `wetdem --help` and its subcommands' help by Debian's help2man
# (cmake/WetdemManPage.cmake) at build time, installed as share/man/man1/wetdem.1.gz;
# skipped with a message when help2man is missing.
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/wetdem.1.gz
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
                     COMMAND ${CMAKE_COMMAND} -DWETDEM=$<TARGET_FILE:wetdem> -DHELP2MAN=${HELP2MAN} -DOUT=${PROJECT_BINARY_DIR}/man
                             -P ${PROJECT_SOURCE_DIR}/cmake/WetdemManPage.cmake
                     DEPENDS wetdem ${PROJECT_SOURCE_DIR}/cmake/WetdemManPage.cmake ${PROJECT_SOURCE_DIR}/python/plot_paper.py
                             ${PROJECT_SOURCE_DIR}/python/render.py
                     COMMENT "Man page wetdem.1 (help2man)" VERBATIM)
  add_custom_target(wetdem_manpage ALL DEPENDS ${PROJECT_BINARY_DIR}/man/wetdem.1.gz)
  install(FILES ${PROJECT_BINARY_DIR}/man/wetdem.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found: no man page (apt install help2man to get it)")
endif()

# The package's copyright file (share/doc/wetdem/copyright) in the machine-readable
# debian/copyright format, with LICENSE as its license text.
file(READ ${PROJECT_SOURCE_DIR}/LICENSE _license)
string(REGEX REPLACE "\n+$" "" _license "${_license}")
string(REGEX MATCH "Copyright \\(c\\) [^\n]*" _copyright_line "${_license}")
string(REGEX REPLACE "^Copyright \\(c\\) " "" _copyright_holder "${_copyright_line}")
string(REGEX REPLACE "\n\n" "\n.\n" _license_body "${_license}")
string(REGEX REPLACE "\n" "\n " _license_body "${_license_body}")
file(WRITE ${PROJECT_BINARY_DIR}/copyright
     "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/\n"
     "Upstream-Name: wetdem\n"
     "Source: the wetdem source tree (git archive)\n\n"
     "Files: *\n"
     "Copyright: ${_copyright_holder}\n"
     "License: BSD-3-Clause\n"
     " ${_license_body}\n")
install(FILES ${PROJECT_BINARY_DIR}/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package of the same files (cpack -G DEB in the build directory), configured with
# -DWETDEM_NATIVE=OFF (see above; the CPack options file written here refuses a native build).
# Depends: the Python packages the plot and render scripts import, and the shared libraries
# the binary links (dpkg-shlibdeps: fmt, toml++, libgomp, HDF5 and Open MPI when linked).
# Recommends ffmpeg (wetdem render --movie); Suggests python3-vtk9 (only for reading
# base64-encoded .vtp snapshots in render), openmpi-bin (mpirun for MPI sweeps) and
# python3-gsd / python3-h5py (reading trajectory.gsd / trajectory.h5 from Python).
set(CPACK_PACKAGE_NAME wetdem)
set(CPACK_PACKAGE_VENDOR "the wetdem authors")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "2D discrete-element simulator of sheared wet and dry granular packs")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "the wetdem authors")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, python3-matplotlib, python3-pandas")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ffmpeg")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-vtk9, openmpi-bin, python3-gsd, python3-h5py")
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/WetdemCPackOptions.cmake)
if(WETDEM_NATIVE AND NOT WETDEM_FUZZ)
  file(WRITE ${PROJECT_BINARY_DIR}/WetdemCPackOptions.cmake
       "message(FATAL_ERROR \"cpack: this build is -march=native (WETDEM_NATIVE=ON), which binds the package to the build \"\n"
       "                    \"machine's CPU; configure with -DWETDEM_NATIVE=OFF (cmake --preset package) for a package\")\n")
else()
  file(WRITE ${PROJECT_BINARY_DIR}/WetdemCPackOptions.cmake "# a portable build (WETDEM_NATIVE=OFF): cpack may package it\n")
endif()
include(CPack)
