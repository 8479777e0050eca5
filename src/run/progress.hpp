#pragma once
// What a run prints on the terminal (stderr): the opening line, the shortened-protocol
// note, a progress line with an ETA at most every 2 s, and the closing lines.
#include <chrono>
#include <cstdint>
#include <string>

#include "io/json.hpp"
#include "sim/sim_config.hpp"

namespace wetdem {
class Simulation;
}

namespace wetdem::run {

class Progress {
 public:
  Progress(bool quiet, const Simulation& sim);
  void banner(const Simulation& sim, const SimConfig& cfg, const std::string& out, bool resumed) const;
  /// After step s: a progress line when 2 s have passed (always when done).
  void tick(const Simulation& sim, const SimConfig& cfg, bool done);
  void interrupted(int sig, std::int64_t step, const std::string& out) const;
  /// The closing lines: the table of measured means ± errors and the warnings of
  /// result_text(), then "done" or, for a shear cell cut by time.t_end, that it was cut.
  void finished(const Simulation& sim, const io::JsonDoc& summary, double wall_seconds, const std::string& out) const;
  bool quiet() const { return quiet_; }
  /// The run is the built-in default (RunOptions::builtin_default): phase limits are a NOTE.
  void set_builtin_default(bool b) { builtin_default_ = b; }
  /// Plain lines (no carriage return) when the progress stream is not a terminal: a log
  /// file or a batch system (Slurm) gets one line per report instead of a redrawn line.
  bool plain() const { return plain_; }

 private:
  using clock = std::chrono::steady_clock;
  bool quiet_;
  bool plain_;
  bool builtin_default_ = false;
  clock::time_point last_;
  std::int64_t last_step_;
};

/// The end-of-run text from summary.json's document: a table of the measured means ± their
/// standard errors over the measure cycles (shear cell: P_cf; Lees–Edwards: μ_eff, p, γ̇,
/// I, Co and the strain; both: E_diss, E_bb, E_l and the residual per particle per cycle;
/// each row only where cycles.csv has its column) and a WARNING line for every phase that
/// ended at its cycle or time limit instead of converging. `builtin_default`: the run is
/// the built-in default, whose shortened phases stop at their limits by design; those lines
/// are a NOTE then. "" for a run without measure cycles and without such lines.
std::string result_text(const io::JsonDoc& summary, bool builtin_default = false);

/// "≤ 12 s" (shear cell after compression: at most the cycles left), "12 s" (fixed end
/// time), "?" (still compressing).
std::string eta_text(const Simulation& sim, const SimConfig& cfg, double steps_per_second);

}  // namespace wetdem::run
