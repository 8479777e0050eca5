# Build step (cmake -P): the man page wetdem.1.gz from the command's own help, with
# Debian's help2man. `wetdem --help` and `--version` give NAME, SYNOPSIS, DESCRIPTION and
# OPTIONS; the help of every subcommand (plot and render with their scripts' options) goes
# in as a section of its own through an include file.
#   -DWETDEM=<binary> -DHELP2MAN=<help2man> -DOUT=<dir>
set(subcommands run config sweep plot render)
set(inc "${OUT}/wetdem.h2m")
file(WRITE "${inc}" "")
foreach(sub ${subcommands})
  execute_process(COMMAND "${WETDEM}" ${sub} --help OUTPUT_VARIABLE help ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "wetdem ${sub} --help failed (${rc})")
  endif()
  # the command as users type it, not the build tree's path
  string(REPLACE "${WETDEM}" "wetdem" help "${help}")
  # roff: a leading dot or quote would be a request; backslashes are escapes
  string(REPLACE "\\" "\\\\" help "${help}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" help "${help}")
  string(TOUPPER "${sub}" up)
  file(APPEND "${inc}" "\n[COMMAND ${up}]\n.nf\n${help}\n.fi\n")
endforeach()
file(APPEND "${inc}" "\n[SEE ALSO]\nThe documentation in /usr/share/doc/wetdem (README.md, docs/config.md, docs/outputs.md, docs/visualization.md).\n")
execute_process(COMMAND "${HELP2MAN}" --no-info --section=1 --locale=C.UTF-8 --include=${inc}
                        "--name=2D discrete-element simulation of sheared wet and dry granular packs"
                        --output=${OUT}/wetdem.1 "${WETDEM}"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "help2man failed (${rc}): ${err}")
endif()
# compressed as Debian packages ship man pages (-n: no time stamp, reproducible)
execute_process(COMMAND gzip -9nf "${OUT}/wetdem.1" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gzip of wetdem.1 failed (${rc})")
endif()
