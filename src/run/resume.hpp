#pragma once
// What a run does with its output directory (docs/reliability.md):
//   - a fresh run replaces the files of an earlier run there (wetdem's own names only);
//   - `--resume DIR` of a complete run does nothing; of a run that failed a numerical
//     health check is refused (it would only fail again); otherwise it continues from
//     DIR/checkpoint.bin, whose header (verified whole) carries the run's config.
#include <cstdint>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "sim/checkpoint.hpp"

namespace wetdem::run {

struct StartDecision {
  bool nothing_to_do = false;  ///< --resume of a complete run
  config::Tree tree;           ///< the config to run: the given one, or the checkpoint's
  RunnerState rs;              ///< the checkpoint's runner part on resume
  /// --resume of a run killed before its first checkpoint (its mark and config.toml, no
  /// checkpoint): it starts again from step 0 with its config.toml and run id
  bool from_start = false;
  std::string run_id, config_file_text;
  std::string
      checkpoint;  ///< the checkpoint resumed from: checkpoint.bin, or checkpoint.prev.bin where that one is damaged
};

/// Decide how to start in `out`. Throws InputError for a directory that cannot be resumed.
/// `changing`: a resume with --set (end conditions): a complete run is not "nothing to do".
StartDecision decide_start(const config::Tree& given, const std::string& out, bool resume, bool changing = false);

/// The keys `wetdem run --resume DIR --set KEY=VALUE` may change (docs/extend.md): the end
/// conditions (a run's trajectory up to its old end does not depend on them) and settings
/// that change no output byte. Everything else needs a new run (`--from DIR`).
std::vector<std::string> resume_keys();
/// The keys a new run `--from DIR` may not change: they make the particles or the scenario.
std::vector<std::string> from_fixed_keys();

/// Apply the --set overrides of a resume to the checkpoint's config `t`. Throws InputError
/// for a key not in resume_keys() (naming those and --from). Returns the changes
/// ("protocol.measure_cycles: 3 -> 5", one per key whose value changed; empty: none).
std::vector<std::string> apply_resume_sets(config::Tree& t, const std::vector<std::string>& sets);
/// The key check of apply_resume_sets alone (before anything is read).
void check_resume_sets(const std::vector<std::string>& sets);

/// Create `out` (and out/snapshots when snapshots are written). Throws InputError; a
/// directory this call created is removed again when a later level fails.
void make_out_dirs(const std::string& out, bool snapshots_on);

/// Remove the files of an earlier run in `out`, so that nothing of it (a checkpoint or a
/// "complete" summary above all) can be mistaken for part of the new run.
void clear_previous_run(const std::string& out);

/// Remove the temporaries of a killed process before continuing its run.
void remove_stale_files(const std::string& out, bool snapshots_on);

/// The mark of a run directory: OUT/.wetdem-run holds the run id and the hash of the
/// config.toml wetdem wrote, so that wetdem can tell its own files from a user's and a
/// checkpoint of this run from one copied in from another.
inline constexpr const char* kRunMark = ".wetdem-run";
/// The run lock: locked (fcntl F_SETLK) by the process that runs in the directory (released when it dies).
inline constexpr const char* kRunLock = ".wetdem.lock";

struct RunMark {
  bool present = false, valid = false;
  std::string run_id;
  std::uint64_t config_hash = 0;
  /// The config the run had before an extension changed it (0: none): while the switch is
  /// under way the checkpoint and config.toml may still hold that one.
  std::uint64_t previous_config_hash = 0;
};
RunMark read_run_mark(const std::string& out);
void write_run_mark(const std::string& out, const std::string& run_id, const std::string& config_text,
                    std::uint64_t previous_config_hash = 0);
std::string new_run_id();
std::uint64_t text_hash(const std::string& s);

/// wetdem's own file names at the top of a run directory / in its snapshots/.
bool is_run_file(const std::string& name);
bool is_snapshot_file(const std::string& name);
bool is_map_file(const std::string& name);  ///< in its maps/ (profiles.map)

/// Before a fresh run into `out` (reads only): refuse (InputError) when `out` holds a file
/// wetdem would overwrite but did not write (no valid mark, or a config.toml that is not
/// the one wetdem wrote), or a complete earlier run unless `force`.
void check_fresh_dir(const std::string& out, bool force);

/// Before a resume: the checkpoint must belong to the directory's run (run id and config
/// hash of the mark) and config.toml, where present, be the checkpoint's config.
void check_resume_binding(const std::string& out, const RunnerState& rs);

/// An exclusive lock on a run directory for the lifetime of the object (fcntl lock on
/// OUT/.wetdem.lock; the kernel knows the holder pid). Throws InputError naming the holder.
class RunLock {
 public:
  explicit RunLock(const std::string& out);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
  std::string out_;
  bool created_ = false;  ///< this lock made OUT/.wetdem.lock: removed again if no run was started there (no mark)
};

/// The pid of the process holding the run lock of `out` (0: none, or no lock file); reads
/// only (a new run --from a directory must not read a checkpoint being replaced).
long run_lock_holder(const std::string& out);

inline std::string checkpoint_path(const std::string& out) {
  return out + "/checkpoint.bin";
}
/// The older of the two alternating checkpoints: before a checkpoint is written the
/// previous one is renamed to this name, so a damaged (or half-replaced) newest one falls
/// back to it.
inline std::string previous_checkpoint_path(const std::string& out) {
  return out + "/checkpoint.prev.bin";
}

/// The runner part of the newest checkpoint of run directory `out`, the whole file verified
/// (magic, version, length, checksum); when that one is damaged or missing, of the older one,
/// with a warning on stderr ("<doing> from the older checkpoint …"). `path` gets the file
/// read. Throws the newest one's InputError when neither can be read.
RunnerState read_newest_checkpoint_header(const std::string& out, const char* doing, std::string& path);

}  // namespace wetdem::run
