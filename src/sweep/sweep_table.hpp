#pragma once
// The sweep's own files in its output directory:
//   runs.csv             one row per planned run: index, directory, varying values, context
//   sweep_manifest.json  the sweep as expanded (for the record and for the plot scripts)
//   sweep.csv            one row per run: runs.csv's columns, the run's status, and the
//                        measure-cycle mean and standard error of every numeric
//                        cycles.csv column, copied digit for digit from its summary.json.
// sweep.csv holds no timings or paths outside the sweep, so an uninterrupted, a resumed
// and an MPI sweep give the same bytes (a test checks it).
#include <string>
#include <vector>

#include "sweep/sweep_plan.hpp"

namespace wetdem::sweep {

/// cycles.csv columns that sweep.csv averages (all numeric ones but cycle/start/end).
std::vector<std::string> averaged_columns();

std::string runs_csv(const SweepSpec& spec, const std::vector<RunSpec>& runs);
std::string manifest_json(const SweepSpec& spec, const std::vector<RunSpec>& runs);
/// Header of sweep.csv.
std::string sweep_csv_header(const SweepSpec& spec);
/// A run's status for sweep.csv: complete, failed, interrupted (summary.json's),
/// pending (not started or no summary yet), stale (its directory holds another config).
std::string run_status(const RunSpec& run, const std::string& run_dir);
/// One row of sweep.csv for a run whose directory is run_dir.
std::string sweep_csv_row(const RunSpec& run, const std::string& run_dir);
/// The whole sweep.csv from the run directories under out_dir.
std::string sweep_csv(const SweepSpec& spec, const std::vector<RunSpec>& runs, const std::string& out_dir);

/// CSV cell: quoted when it contains a comma, quote or newline.
std::string csv_cell(const std::string& s);

}  // namespace wetdem::sweep
