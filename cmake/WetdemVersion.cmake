# The version every output reports (wetdem --version, summary.json, OUT/config.toml):
# PROJECT_VERSION from project(), plus the git commit of the source tree, written to
# ${PROJECT_BINARY_DIR}/generated/wetdem_version.hpp by cmake/WetdemVersionStamp.cmake.
# That runs now (configure) and at every build (target wetdem_version, which every library
# layer and the command depend on): a stamp taken only at configure time went stale with
# each `git pull` and rebuild, and outputs then named a commit they were not built from.
set(_wetdem_stamp_args -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/wetdem_version.hpp
    -DVERSION=${PROJECT_VERSION} -DTEMPLATE=${CMAKE_CURRENT_LIST_DIR}/wetdem_version.hpp.in
    -P ${CMAKE_CURRENT_LIST_DIR}/WetdemVersionStamp.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${_wetdem_stamp_args} RESULT_VARIABLE _wetdem_stamp_rc)
if(NOT _wetdem_stamp_rc EQUAL 0)
  message(FATAL_ERROR "cmake/WetdemVersionStamp.cmake failed (${_wetdem_stamp_rc})")
endif()
file(STRINGS ${PROJECT_BINARY_DIR}/generated/wetdem_version.hpp _wetdem_full REGEX "WETDEM_VERSION_FULL")
string(REGEX REPLACE ".*\"(.*)\".*" "\\1" _wetdem_full "${_wetdem_full}")
message(STATUS "wetdem version ${_wetdem_full}")
add_custom_target(wetdem_version COMMAND ${CMAKE_COMMAND} ${_wetdem_stamp_args}
                  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/wetdem_version.hpp
                  COMMENT "git commit for the version stamp" VERBATIM)
