#pragma once
// Output files that survive a kill at any moment:
//  - write_atomic(): whole files (config.toml, final_state.csv, summary.json) are
//    written to a temporary file in the same directory, fsync'ed, then renamed over the
//    target, so a reader sees the old file or the new one, never a half one;
//  - StreamFile: row-by-row files (timeseries.csv, cycles.csv, ...) are written as
//    NAME.partial while the run goes on and renamed to NAME when it ends. A killed run
//    leaves only .partial files; `wetdem run --resume` truncates them to the length
//    recorded in the last checkpoint and continues them.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace wetdem::io {

/// Write `content` to `path` atomically. Throws RuntimeError on failure (disk full, ...).
/// `sync_dir`: also fsync the directory, so that the rename itself survives a crash of
/// the machine (checkpoints; a killed process never needs it).
void write_atomic(const std::string& path, const std::string& content, bool sync_dir = false);

/// Remove the NAME.tmp.PID files that write_atomic() leaves when its process is killed,
/// for the NAMEs `ours` accepts only (a user's own `x.tmp.123` is never touched).
void remove_stale_temporaries(const std::string& dir, bool (*ours)(const std::string& name));

/// Create a directory (and parents). Throws InputError if impossible (e.g. not writable);
/// then nothing of the path that did not exist before is left.
void make_dirs(const std::string& path);
bool file_exists(const std::string& path);  ///< false also for a path the system cannot look up (too long, ...)
/// Refuse (InputError) an input path `what` ("config file", "particles.file") that is not a
/// regular file: too long for the system, a directory, or a FIFO, socket or device (reading
/// one would block or never end). A missing file passes (the caller reports it in its words).
/// `kind`: what it should be ("a TOML file").
void check_input_file(const std::string& path, const std::string& what, const char* kind);
/// `s` for an error message: whole when short, else its start and its length (a value of
/// megabytes is never echoed back whole).
std::string shortened(const std::string& s, std::size_t max = 160);
std::string read_file(const std::string& path);

class StreamFile {
 public:
  StreamFile() = default;
  ~StreamFile();
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;

  /// Open NAME.partial, truncated to `offset` bytes (0: new file). With offset > 0 the
  /// file must exist and be at least that long.
  void open(const std::string& path, std::uint64_t offset = 0);
  void write(const std::string& s);
  void flush();  ///< fflush + fsync
  std::uint64_t offset() const { return offset_; }
  /// Flush, close and rename NAME.partial to NAME.
  void finish();
  bool is_open() const { return f_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::uint64_t offset_ = 0;
};

/// Format a double for CSV/JSON: shortest representation that round-trips ("nan", "inf").
/// (JSON documents: io/json.hpp.)
std::string num(double v);

/// CSV row builder.
class CsvRow {
 public:
  CsvRow& add(double v);
  CsvRow& add(std::int64_t v);
  CsvRow& add(const std::string& s);
  std::string str() const { return line_ + "\n"; }

 private:
  void sep() {
    if (!first_) line_ += ',';
    first_ = false;
  }
  std::string line_;
  bool first_ = true;
};

std::string csv_header(const std::vector<std::string>& cols);

}  // namespace wetdem::io
