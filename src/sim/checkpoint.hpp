#pragma once
// Checkpoints: the complete state of a run (particles, pair list with contact and bridge
// history, walls and their drivers, energy ledger, cycle and α-bin accumulators, D²min
// interval, RNG, phase/cycle, and the lengths of the streaming output files), written
// atomically (temp file, fsync, rename) with a format version and an FNV-1a checksum.
// A run resumed from a checkpoint is bit-identical to one that never stopped.
//
// File layout: "WETDEMCK" | u32 version | u32 reserved | u64 payload bytes | payload | u64 checksum,
// the payload a list of named, typed fields (io/binio.hpp FieldWriter), each piece of
// state (particles, pair list, scenario, statistics, ...) writing its fields explicitly;
// the checksum (FNV-1a, 64 bit) over everything before it, header included. A file is
// verified completely (magic, then version, then length, then checksum) before any of
// it is used, and a Simulation is only modified once the whole payload has been parsed
// and checked: a bad file is refused with an InputError, never half-loaded.
#include <cstdint>
#include <string>
#include <vector>

#include "state/particles.hpp"

namespace wetdem {

class Simulation;

inline constexpr std::uint32_t kCheckpointVersion =
    8;  // 2: pair rupture energies, spill pairs, header checksum; 3: block_rows;
        // 4: named, typed fields (io/binio.hpp FieldWriter); 5: run_id;
        // 6: e_bf (bridges formed apart), Lees–Edwards; 7: at_end and the stream
        // lengths before the end-only rows (extension), driven_work; 8: bridge events
        // (events.csv's lengths, the bridges' births), the cycle's N_b decreases

/// What the runner stores next to the simulation state.
struct RunnerState {
  std::string config_text;  ///< resolved config of the run
  std::string run_id;       ///< the run's id (OUT/.wetdem-run): binds the checkpoint to its directory
  std::uint64_t off_timeseries = 0, off_cycles = 0, off_bins = 0, off_snap_index = 0, off_dump = 0;
  std::uint64_t off_events = 0;  ///< events.csv (output.events)
  std::int64_t snapshot_count = 0;
  double wall_seconds = 0;  ///< wall time spent before this checkpoint
  /// The run reached its end (the final checkpoint, or one written after the last step).
  /// The end adds rows off the output grid (the last timeseries.csv row, the last
  /// snapshot); end_off_* are the stream lengths before them, where an extended run
  /// (`--resume DIR --set protocol.measure_cycles=N`, docs/extend.md) continues.
  bool at_end = false;
  std::uint64_t end_off_timeseries = 0, end_off_cycles = 0, end_off_bins = 0, end_off_snap_index = 0, end_off_dump = 0;
  std::uint64_t end_off_events = 0;
  std::int64_t end_snapshot_count = 0;
  /// The streams end before the rows of the current step (an extension has just cut them):
  /// the resume writes that step's rows on the output grid first.
  bool end_rows_pending = false;
  /// The run writes profiles.csv (output.profiles): its lengths are in the checkpoint
  /// (only then: a run without it has the checkpoint it had before the output existed).
  bool profiles = false;
  std::uint64_t off_profiles = 0, end_off_profiles = 0;
  /// The same for profiles_alpha.csv (profiles.alpha).
  bool profiles_alpha = false;
  std::uint64_t off_profiles_alpha = 0, end_off_profiles_alpha = 0;
};

/// Serialise the state to `path` atomically.
void write_checkpoint(const std::string& path, const Simulation& sim, const RunnerState& rs);

/// Read only the runner part and the config text (to rebuild the Simulation first).
RunnerState read_checkpoint_header(const std::string& path);

/// The step the checkpoint was written at.
std::int64_t read_checkpoint_step(const std::string& path);

/// The particles stored in the checkpoint as specs in id order (to rebuild a `particles`
/// scenario without its input file, which a resume does not need).
std::vector<ParticleSpec> read_checkpoint_particles(const std::string& path);

/// Overwrite the state of `sim` (built from the same config) from the checkpoint.
/// Throws InputError if the file is truncated, corrupted, of another version, or does
/// not match the simulation.
void load_checkpoint(const std::string& path, Simulation& sim, RunnerState& rs);

/// The particles, pair list (springs, bridges), neighbour references and scenario state
/// of the checkpoint into `sim` (built from another config with the same particles), for
/// a new run from it (`--from`; then Simulation::start_as_new_run). Throws InputError as
/// load_checkpoint.
void load_checkpoint_as_new_run(const std::string& path, Simulation& sim);

}  // namespace wetdem
