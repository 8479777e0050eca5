#pragma once
// Shared helpers for the tests: configs in code, small scenarios, running the CLI.
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "io/config.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "state/particles.hpp"

namespace wetdem::test {

/// A config tree from "key=value" assignments on top of the defaults.
config::Tree tree(const std::vector<std::string>& sets);
/// Resolved config for the particles scenario (t_end etc. set; file not needed when
/// constructing Simulation from specs).
SimConfig particles_config(const std::vector<std::string>& sets = {});

/// A random polydisperse configuration without overlaps at packing fraction `phi`
/// in a periodic box of width lx and height ly (random sequential addition).
std::vector<ParticleSpec> random_gas(std::uint64_t seed, std::size_t n, double lx, double ly, double dmin, double dmax,
                                     double speed, double min_gap = 0.0);

/// A dense pack: a periodic triangular lattice (nx × ny sites, spacing a) of disks with
/// diameters uniform in [dmin, dmax] (dmax < a: no overlaps), random velocities up to
/// `speed`. Box: [0, nx a) × [0, ny a √3/2).
std::vector<ParticleSpec> lattice_pack(std::uint64_t seed, int nx, int ny, double a, double dmin, double dmax,
                                       double speed);

/// Run the wetdem binary with arguments; returns the exit code; output in `out`.
int run_cli(const std::string& args, std::string* out = nullptr);

/// A fresh empty temporary directory (removed by the test when it wants).
std::string temp_dir(const std::string& tag);

std::string read_text(const std::string& path);

/// summary.json without the fields that measure time (wall_seconds, ns_per_*, threads,
/// the timers_seconds object): what two runs of the same work must agree on byte for byte.
std::string summary_without_timing(const std::string& json);

/// A CSV file as named columns of strings (header row first).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const;  ///< throws if missing
  double num(std::size_t row, const std::string& name) const { return std::stod(rows[row][col(name)]); }
  const std::string& str(std::size_t row, const std::string& name) const { return rows[row][col(name)]; }
};
Csv read_csv(const std::string& path);
void write_text(const std::string& path, const std::string& text);

// Child processes (tests that kill a run at a chosen moment)

/// `sh -c "exec CMD"` in its own session, so that a signal to the process group reaches
/// only it; `exec` is not added when CMD starts with it.
int spawn_sh(const std::string& cmd);
/// Wait for the child `pid`: its exit code, or 128 + the signal that ended it.
int wait_rc(int pid);
/// Wait until `path` exists (at most `seconds`); with a `pid`, stop early when that child
/// ends. True when the file exists (and the child, if given, still runs).
bool wait_for_file(const std::string& path, int pid = -1, double seconds = 120.0);
/// Every regular file under `dir` (links not followed), relative path and contents, sorted.
std::vector<std::pair<std::string, std::string>> dir_contents(const std::string& dir);

}  // namespace wetdem::test
