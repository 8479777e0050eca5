#pragma once
// The files a run streams while it steps: timeseries.csv, cycles.csv, alpha_bins.csv, events.csv
// (as NAME.partial until the end, io::StreamFile) and the snapshots, with the lengths a
// checkpoint records so that a resumed run continues them byte for byte.
#include <string>

#include "io/files.hpp"
#include "io/snapshot.hpp"
#include "run/output_schemas.hpp"
#include "sim/checkpoint.hpp"
#include "sim/simulation.hpp"
#include "sim/snapshot_frame.hpp"

namespace wetdem::run {

/// Before a resume touches anything: every stream the checkpoint continues (NAME.partial, or
/// NAME where the run was finishing) must exist and be at least as long as the checkpoint
/// records; else the checkpoint cannot be used with these files (InputError naming the file).
void check_stream_lengths(const std::string& out, const RunnerState& rs);

class RunFiles {
 public:
  RunFiles(const std::string& out, const SimConfig& cfg, bool cycles);
  /// Open the streams: new ones with their headers (the columns of the run's capabilities,
  /// output_schemas.hpp), or continued at the checkpoint's lengths with the columns of the
  /// header already there.
  void open(bool resume, const RunnerState& rs, const Simulation& sim);
  void timeseries(const Simulation& sim, const Sample& s);
  /// The columns this run writes.
  const Schema<TimeseriesRow>& timeseries_columns() const { return ts_schema_; }
  const Schema<CycleRow>& cycles_columns() const { return cyc_schema_; }
  /// A cycle ended: its cycles.csv row, alpha_bins.csv rows (and profiles.csv rows).
  void cycle(const StepEvents& ev);
  /// profiles.every: a window of a scenario without cycles ended (its profiles.csv rows, its map).
  void window(const StepEvents& ev);
  /// output.events: the bridge events of the last force pass (events.csv).
  void events(const Simulation& sim);
  /// A snapshot; with a trajectory file (output.h5md, output.gsd) its frame carries the
  /// ledger and stored energies (timeseries.csv's energy columns) as observables.
  void snapshot(const Simulation& sim);
  bool snapshots_on() const { return snapshots_on_; }
  /// Flush everything to disk and record the lengths in rs.
  void flush(RunnerState& rs);
  /// Close the streams and give them their final names.
  void finish();

 private:
  bool cycles_, snapshots_on_, trajectory_, events_on_;
  /// profiles.csv's, profiles_alpha.csv's rows and the map of a cycle or window.
  void profiles(const StepEvents& ev, const char* map_prefix);
  bool profiles_on_;  ///< output.profiles: profiles.csv
  bool alpha_on_;     ///< profiles.alpha: profiles_alpha.csv
  bool maps_on_;      ///< profiles.map: maps/*.vti, maps.pvd
  io::StreamFile prof_, prof_alpha_;
  std::string out_;
  io::StreamFile ts_, cyc_, bins_, ev_;
  Schema<TimeseriesRow> ts_schema_ = timeseries_schema();
  Schema<CycleRow> cyc_schema_ = cycles_schema();
  Schema<BinRow> bin_schema_ = alpha_bins_schema();
  SnapshotWriter snaps_;
};

}  // namespace wetdem::run
