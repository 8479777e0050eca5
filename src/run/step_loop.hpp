#pragma once
// The step loop of a run: step, write the rows due, check health, checkpoint, react to
// a signal, report progress. The physics is Simulation's; this only orders the outputs.
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "run/progress.hpp"
#include "run/run_files.hpp"
#include "run/summary.hpp"

namespace wetdem::run {

/// One run in progress: the simulation and everything written alongside it.
struct RunContext {
  RunContext(Simulation& s, const SimConfig& c, std::string out_dir, int nthreads, bool quiet, RunnerState state);
  Simulation& sim;
  const SimConfig& cfg;
  std::string out;
  int threads;
  RunnerState rs;
  RunFiles files;
  Progress progress;
  std::vector<CycleRow> measure;  ///< cycles.csv rows of the measure phase (for summary.json)
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::int64_t start_step;
  std::function<bool(Simulation&)> callback;  ///< RunOptions::callback
  std::int64_t callback_every = 0;
  io::JsonDoc last_summary;  ///< the document write_summary wrote last (the end-of-run table reads it)

  /// Seconds since this process started stepping.
  double elapsed() const;
  /// Flush the streams and write checkpoint.bin (with the wall time so far).
  void checkpoint();
  void write_summary(const std::string& status, const std::string& message, const std::string& failure);
};

/// Write `rs` and the state of `sim` as OUT/checkpoint.bin, the previous one kept as
/// checkpoint.prev.bin (the two alternating checkpoints, docs/reliability.md).
void write_checkpoints(const std::string& out, const Simulation& sim, const RunnerState& rs);

/// Step until the run is done (returns 0, after a final checkpoint) or a signal arrives
/// (returns 128 + signal, after a checkpoint and an "interrupted" summary) or the callback
/// says stop (returns kStoppedByCallback, the same way). The caller
/// holds the SignalGuard (run/signals.hpp) for as long as the run writes.
int step_loop(RunContext& run);

/// Whether a finished run ended at time.t_end rather than at the end of its protocol
/// (always for a `particles` run; for a shear cell: the protocol was cut).
bool ended_by_t_end(const Simulation& sim);

/// One step; a numerical failure inside it becomes a HealthError that names a particle
/// with a non-finite state first whenever there is one (the root cause).
StepEvents guarded_step(Simulation& sim, const SimConfig& cfg);

}  // namespace wetdem::run
