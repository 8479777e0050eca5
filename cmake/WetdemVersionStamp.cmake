# Writes OUT (generated/wetdem_version.hpp) from TEMPLATE: VERSION plus the git commit of the
# source tree SRC, with "-dirty" when tracked files differ from it. Run by
# cmake/WetdemVersion.cmake at configure time and again at every build (target
# wetdem_version), so a rebuild after `git pull` or an edit reports the commit it was built
# from. configure_file rewrites OUT only when its text changes: an unchanged commit costs no
# recompilation. A source tree without git (a release tarball, a Debian source package)
# gets "unknown".
#   cmake -DSRC=... -DOUT=... -DVERSION=... -DTEMPLATE=... -P WetdemVersionStamp.cmake
set(WETDEM_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SRC}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SRC}" rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc ERROR_QUIET)
  if(_rc EQUAL 0 AND _commit)
    set(WETDEM_GIT_COMMIT "${_commit}")
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SRC}" status --porcelain --untracked-files=no
                    OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc2 ERROR_QUIET)
    if(_rc2 EQUAL 0 AND _dirty)
      set(WETDEM_GIT_COMMIT "${WETDEM_GIT_COMMIT}-dirty")
    endif()
  endif()
endif()
if(WETDEM_GIT_COMMIT STREQUAL "unknown")
  set(WETDEM_VERSION_FULL "${VERSION} (commit unknown)")
else()
  set(WETDEM_VERSION_FULL "${VERSION} (git ${WETDEM_GIT_COMMIT})")
endif()
configure_file("${TEMPLATE}" "${OUT}" @ONLY)
