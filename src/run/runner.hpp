#pragma once
// Running a simulation with its outputs (docs/outputs.md): the resolved config,
// timeseries.csv, cycles.csv, alpha_bins.csv, final_state.csv, summary.json, progress
// lines, and the reaction to SIGINT/SIGTERM. The physics lives in Simulation; src/run
// only decides what is written when:
//   resume.*       what to do with the output directory and a checkpoint
//   step_loop.*    the loop: step, rows, health checks, checkpoints, signals
//   run_files.*    the streamed files;  output_schemas.* their columns
//   summary.*      summary.json;  progress.* the terminal;  signals.* SIGINT/SIGTERM
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "sim/sim_config.hpp"

namespace wetdem {

class Simulation;

struct RunOptions {
  std::string out_dir = "out";
  int threads = 1;
  bool quiet = false;
  bool resume = false;  ///< continue the run in out_dir from its checkpoint
  bool force = false;   ///< a fresh run may replace a complete earlier run (wetdem's own files only)
  /// With resume: --set overrides of end conditions (run::resume_keys(); docs/extend.md),
  /// which may extend a finished run.
  std::vector<std::string> resume_sets;
  /// A new run from the last state of the run in this directory (its checkpoint), with
  /// the given config (docs/extend.md).
  std::string from_dir;
  /// a CONFIG file was given: with --from, the new run's config is that file (and --set);
  /// without one it is the source's config with the --set overrides on top
  bool config_file_given = false;
  /// the run is the built-in default (no CONFIG, no --set, no --from): its shortened
  /// phases stop at their limits by design, which the end of the run reports as a NOTE
  bool builtin_default = false;
  /// Called after every `callback_every`-th step (by step count; not after the last one)
  /// with the running simulation, after that step's outputs and health check; false stops
  /// the run as a signal does (a checkpoint, an "interrupted" summary; --resume continues
  /// it) and run_simulation returns kStoppedByCallback. The Python module's run(callback=).
  std::function<bool(Simulation&)> callback;
  std::int64_t callback_every = 0;
};

/// run_simulation's exit code when RunOptions::callback stopped the run.
inline constexpr int kStoppedByCallback = 3;

/// Run to the end. Returns the process exit code (0 success; 1 runtime failure after
/// writing what could be written; 130/143 when stopped by a signal after a checkpoint).
/// Throws InputError for bad input before anything is written.
int run_simulation(const config::Tree& tree, const RunOptions& opt);

class Simulation;
struct SimConfig;

/// The scenario's checks of a freshly built Simulation before its first step
/// (Scenario::check_initial: a periodic particle box must be more than twice the
/// interaction range); run_simulation calls it, and the Python module too. Throws
/// InputError.
void check_periodic_box(const Simulation& sim, const SimConfig& c);

/// Every check a fresh run makes before its first step (the Simulation's constructor: time
/// step against the stiffness, servo stability, the particle file; the periodic box; the
/// initial health check). Throws InputError; writes nothing. `wetdem sweep` runs it for
/// every run of its plan, so that a bad grid value is refused before any run starts.
void check_before_first_step(const SimConfig& cfg);

/// What `wetdem run [CONFIG] --set ... --from DIR` builds before its first step, without a
/// run: the source directory checked and `tree` (the new config: a CONFIG file and --set
/// overrides; `config_file_given` as RunOptions') completed with the source's particle-set
/// keys, then the new run's Simulation at step 0 from DIR's last checkpoint
/// (Simulation::start_as_new_run), checked like a fresh run's. The Python module's
/// Simulation.from_run. Throws InputError with the CLI's messages; writes nothing.
std::unique_ptr<Simulation> simulation_from_run(const std::string& dir, config::Tree& tree, bool config_file_given,
                                                int threads);

/// Columns of timeseries.csv (a contract: docs/outputs.md).
std::vector<std::string> timeseries_columns();

}  // namespace wetdem
