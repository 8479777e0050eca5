#pragma once
// summary.json of a run (docs/outputs.md): status, sizes, derived parameters, the final
// ledger and stored energies, the phases and the measure-cycle averages, timers.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "diag/cycle_stats.hpp"
#include "io/json.hpp"
#include "sim/sim_config.hpp"

namespace wetdem {
class Simulation;
}

namespace wetdem::run {

struct SummaryInput {
  std::string status;       ///< complete, interrupted, failed
  std::string message;      ///< "" for none
  std::string failure;      ///< "health" (numerical) or "io" (an output could not be written); "" for none
  double wall_seconds = 0;  ///< the whole run, earlier processes included
  std::int64_t steps_this_process = 0;
  double wall_this_process = 0;
  int threads = 1;
  std::string ended_by;  ///< protocol, t_end, health, io, signal (summary_json's `ended_by`)
  /// the run's config text: a run started with --from names its source there
  /// (`# provenance.KEY = VALUE` comments), which summary.json repeats as "provenance"
  std::string config_text;
};

/// The `# provenance.KEY = VALUE` comment lines of a config text (a run started with
/// --from DIR: from, run_id, step, t, checkpoint), in order; values as written.
std::vector<std::pair<std::string, std::string>> provenance_of(const std::string& config_text);

io::JsonDoc summary_doc(const Simulation& sim, const SimConfig& c, const std::vector<CycleRow>& measure,
                        const SummaryInput& in);
inline std::string summary_json(const Simulation& sim, const SimConfig& c, const std::vector<CycleRow>& measure,
                                const SummaryInput& in) {
  return io::json_text(summary_doc(sim, c, measure, in));
}

/// measure.per_cycle: mean and standard error over the measure cycles of every numeric
/// cycles.csv column of a run with the capabilities `caps` (output_schemas.hpp) that is
/// not one that identifies the row.
io::JsonDoc per_cycle_averages(const std::vector<CycleRow>& measure, double n_system, unsigned caps = ~0u);
/// summary.json "units": for each file the run wrote, its columns' units (column → unit).
io::JsonDoc units_of_files(const Simulation& sim);

/// The table of summary.json's scalar fields (docs/outputs.md; the field column is the
/// member's path, e.g. `derived.kn_sim`).
std::string summary_markdown();

/// A top-level string field of DIR/summary.json ("status", "failure"); "" when the file,
/// the field or a readable document is missing.
std::string summary_field(const std::string& dir, const std::string& key);

}  // namespace wetdem::run
