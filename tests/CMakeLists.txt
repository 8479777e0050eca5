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

foreach(tier unit validation regression)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*.cpp)
  if(_src)
    add_executable(${tier}_tests ${_src})
    target_link_libraries(${tier}_tests PRIVATE wetdem_testutil GTest::gtest_main wetdem_warnings)
    add_dependencies(${tier}_tests wetdem)
    gtest_discover_tests(${tier}_tests PROPERTIES LABELS ${tier} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
foreach(f ${_py})
  get_filename_component(n ${f} NAME_WE)
  add_test(NAME python.${n} COMMAND /usr/bin/python3 ${f})
  set_tests_properties(python.${n} PROPERTIES LABELS python
    ENVIRONMENT "WETDEM_BINARY=$<TARGET_FILE:wetdem>;WETDEM_PYTHON_DIR=${PROJECT_SOURCE_DIR}/python;WETDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
