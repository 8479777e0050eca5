#pragma once
// `wetdem sweep`: a grid of runs (base config × lists of overrides × seeds).
#include <string>

namespace wetdem::sweep {

/// Run the sweep in SWEEP.toml into out_dir with `jobs` runs at a time (or distributed
/// over MPI ranks when started under mpirun). Returns the exit code.
int run_sweep(const std::string& sweep_file, const std::string& out_dir, int jobs, bool quiet, const char* argv0);

}  // namespace wetdem::sweep
