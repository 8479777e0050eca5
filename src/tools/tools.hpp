#pragma once
// Launch the Python figure and picture scripts (Debian's /usr/bin/python3 with numpy
// and matplotlib) that live in the source tree's python/ folder.
#include <string>
#include <vector>

namespace wetdem::tools {

/// Run python/<script> DIR [extra...]; returns the script's exit code.
int run_python(const std::string& script, const std::string& dir, const std::vector<std::string>& extra, const char* argv0);

/// The python/ folder: $WETDEM_PYTHON_DIR, else the source tree's (compiled in).
std::string python_dir();

}  // namespace wetdem::tools
