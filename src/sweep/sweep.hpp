#pragma once
// `wetdem sweep`: a grid of runs (base config × lists of overrides × seeds).
#include <string>
#include <vector>

namespace wetdem::sweep {

/// Run the sweep in SWEEP.toml into out_dir with `jobs` runs at a time (or distributed
/// over MPI ranks when started under mpirun). `sets` (KEY=VALUE, from --set) apply to
/// every run like lines of the sweep file's [set]. Returns the exit code.
int run_sweep(const std::string& sweep_file, const std::vector<std::string>& sets, const std::string& out_dir, int jobs,
              bool quiet, const char* argv0);

}  // namespace wetdem::sweep
