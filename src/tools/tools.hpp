#pragma once
// Launch the Python figure and picture scripts, installed next to the binary
// (<prefix>/share/wetdem/python) or in the source tree's python/ folder, with the python3
// on PATH when it has numpy, matplotlib and pandas (a user's venv or conda env), else
// Debian's /usr/bin/python3; the command says which on stderr.
#include <string>
#include <vector>

namespace wetdem::tools {

struct PythonChoice {
  std::string path;  ///< the interpreter
  std::string why;   ///< which one it is and why (printed)
};

/// The interpreter for the scripts (see above). Throws RuntimeError when there is none.
PythonChoice choose_python();

/// Run python/<script> DIR [extra...]; returns the script's exit code.
int run_python(const std::string& script, const std::string& dir, const std::vector<std::string>& extra,
               const char* argv0);

/// Print the options of python/<script> (its --help, under a heading), for `wetdem plot
/// --help` and `wetdem render --help`; a note instead when the script or a python3 with
/// its packages is missing. Returns 0.
int print_script_help(const std::string& script);

/// Where the scripts are looked for, in order: $WETDEM_PYTHON_DIR; <prefix>/share/wetdem/python
/// for a binary in <prefix>/bin (installed); the source tree's python/ (compiled in; left out
/// when $WETDEM_NO_SOURCE_TREE is set).
std::vector<std::string> python_dir_candidates();
/// The first candidate that holds plot_paper.py (the first one when none does).
std::string python_dir();

}  // namespace wetdem::tools
