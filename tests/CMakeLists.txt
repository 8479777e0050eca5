# Test tiers (labels): unit (fast, per component), validation (physics against closed
# forms, conservation, budget closure, convergence), regression (whole runs, CLI,
# determinism, restart), python (plot/analysis scripts). Every .cpp in a tier folder is
# part of that tier's executable; every tests/python/test_*.py is one CTest test.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(wetdem_testutil STATIC support/test_support.cpp)
target_include_directories(wetdem_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wetdem_testutil PUBLIC wetdem_core GTest::gtest)
target_compile_definitions(wetdem_testutil PUBLIC
  WETDEM_BINARY="$<TARGET_FILE:wetdem>" WETDEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  WETDEM_SOURCE_DIR_T="${PROJECT_SOURCE_DIR}")

# Files named *_slow_test.cpp (long whole runs, many-seed convergence studies) go into a
# second executable per tier labelled `<tier>_slow` (`-L <tier>` still selects them; the
# sanitizer build drops them with `-LE slow`).
foreach(tier unit validation regression)
  file(GLOB _all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*.cpp)
  set(_fast "")
  set(_slow "")
  foreach(f ${_all})
    if(f MATCHES "_slow_test\\.cpp$")
      list(APPEND _slow ${f})
    else()
      list(APPEND _fast ${f})
    endif()
  endforeach()
  foreach(kind fast slow)
    set(_src ${_${kind}})
    if(_src)
      if(kind STREQUAL "fast")
        set(_exe ${tier}_tests)
        set(_labels ${tier})
      else()
        set(_exe ${tier}_slow_tests)
        set(_labels "${tier}_slow")  # one label: -L validation matches it, -LE slow drops it
      endif()
      add_executable(${_exe} ${_src})
      target_link_libraries(${_exe} PRIVATE wetdem_testutil GTest::gtest_main wetdem_warnings)
      add_dependencies(${_exe} wetdem)
      if(WETDEM_HDF5 AND tier STREQUAL "regression")
        # h5md_test.cpp reads OUT/trajectory.h5 back with the HDF5 C API
        target_include_directories(${_exe} SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
        target_link_libraries(${_exe} PRIVATE ${HDF5_C_LIBRARIES})
        target_compile_definitions(${_exe} PRIVATE WETDEM_TEST_HDF5=1)
      endif()
      # OMP_WAIT_POLICY=PASSIVE: ctest runs two tests at a time on 2 cores, and a test that
      # runs wetdem on 2 threads next to another one would otherwise spin its waiting thread
      # on a core it does not have (a run 50x slower, past the fault tests' 300 s watchdog)
      gtest_discover_tests(${_exe} PROPERTIES LABELS "${_labels}" ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
                           DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endforeach()

# The Python tests see the build tree's wetdem package (PYTHONPATH); those of the compiled
# module exit 77 (skipped, with the reason) when it is not built (WETDEM_PYTHON off/no pybind11).
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
if(WETDEM_PYTHON)
  set(_pypath "${PROJECT_BINARY_DIR}/python")
else()
  set(_pypath "${PROJECT_SOURCE_DIR}/python")  # the pure-Python readers only
endif()
foreach(f ${_py})
  get_filename_component(n ${f} NAME_WE)
  add_test(NAME python.${n} COMMAND /usr/bin/python3 ${f})
  set_tests_properties(python.${n} PROPERTIES LABELS python SKIP_RETURN_CODE 77
    ENVIRONMENT "WETDEM_BINARY=$<TARGET_FILE:wetdem>;WETDEM_PYTHON_DIR=${PROJECT_SOURCE_DIR}/python;WETDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONPATH=${_pypath}")
endforeach()

# The tree keeps the style of .clang-format (scripts/format.sh applies it); skipped (77)
# where clang-format is not installed.
add_test(NAME Style.TreeIsFormatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(Style.TreeIsFormatted PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
