#pragma once
// Output files that survive a kill at any moment:
//  - AtomicFile and write_atomic(): whole files (config.toml, final_state.csv, snapshots,
//    checkpoints) are written to a temporary file in the same directory, fsync'ed, then
//    renamed over the target, so a reader sees the old file or the new one, never a half
//    one. An AtomicFile takes its text in pieces through a Sink, so a file of any size is
//    written with about a megabyte of memory (a large pack's snapshot held whole, in a
//    string that grows, costs more in copies and page faults than its formatting);
//  - StreamFile: row-by-row files (timeseries.csv, cycles.csv, ...) are written as
//    NAME.partial while the run goes on and renamed to NAME when it ends. A killed run
//    leaves only .partial files; `wetdem run --resume` truncates them to the length
//    recorded in the last checkpoint and continues them.
#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wetdem::io {

/// Text or bytes appended in pieces. A sink of its own keeps them all (str()); the sink of
/// an AtomicFile passes them on to its file whenever kDrain bytes are held.
class Sink {
 public:
  static constexpr std::size_t kDrain = std::size_t{1} << 20;
  Sink() = default;
  explicit Sink(std::function<void(std::string_view)> to) : to_(std::move(to)) {}
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;

  template <class... A>
  void print(fmt::format_string<A...> f, A&&... a) {
    fmt::format_to(fmt::appender(buf_), f, std::forward<A>(a)...);
    room();
  }
  /// A piece of kDrain bytes or more goes to the file directly, without a copy.
  void put(std::string_view s);
  void put(char c) {
    buf_.push_back(c);
    room();
  }
  void bytes(const void* p, std::size_t n) { put(std::string_view(static_cast<const char*>(p), n)); }
  Sink& operator+=(std::string_view s) {
    put(s);
    return *this;
  }
  Sink& operator+=(char c) {
    put(c);
    return *this;
  }
  /// A double for CSV: "nan", "inf", "-inf", else the shortest text that round-trips
  /// (io::num() is this, as a string).
  void num(double v);
  /// What a sink of its own holds.
  std::string str() const { return fmt::to_string(buf_); }
  std::string_view view() const { return {buf_.data(), buf_.size()}; }
  void clear() { buf_.clear(); }
  /// Pass on what is held (a sink of its own keeps it).
  void drain();

 private:
  void room() {
    if (to_ && buf_.size() >= kDrain) drain();
  }
  fmt::memory_buffer buf_;
  std::function<void(std::string_view)> to_;
};

/// The text write(sink) gives, as one string (a writer's whole-string form).
template <class Write>
std::string text_of(Write&& write) {
  Sink s;
  write(s);
  return s.str();
}

/// Rows of at least this many items are formatted on several threads by put_rows.
inline constexpr std::size_t kParallelRows = 1 << 14;

/// row(k, sink) for k in [0, n), into `s` in that order. With threads > 1 and n ≥
/// kParallelRows, each thread formats consecutive rows into a sink of its own, a batch at
/// a time, and the pieces are passed on in order: the same text as on one thread. `row`
/// must only read what it formats. An exception of a row is rethrown here.
template <class Row>
void put_rows(Sink& s, std::size_t n, int threads, Row&& row) {
  if (threads <= 1 || n < kParallelRows) {
    for (std::size_t k = 0; k < n; ++k) row(k, s);
    return;
  }
  const auto nt = static_cast<std::size_t>(threads);
  const std::size_t per = 1 << 13;  // rows a thread formats between two passes to `s`
  std::vector<Sink> part(nt);
  std::vector<std::exception_ptr> err(nt);
  for (std::size_t lo = 0; lo < n; lo += per * nt) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::ptrdiff_t t = 0; t < static_cast<std::ptrdiff_t>(nt); ++t) {
      const auto u = static_cast<std::size_t>(t);
      Sink& q = part[u];
      q.clear();
      try {
        for (std::size_t k = lo + u * per, e = std::min(n, lo + (u + 1) * per); k < e; ++k) row(k, q);
      } catch (...) {
        err[u] = std::current_exception();
      }
    }
    for (std::size_t u = 0; u < nt; ++u) {
      if (err[u]) std::rethrow_exception(err[u]);
      s.put(part[u].view());
    }
  }
}

/// A file written atomically, in pieces: what out() is given goes to PATH.tmp.PID, which
/// commit() fsyncs and renames over PATH. Destroyed without commit() (an exception while
/// writing), the temporary file is removed and PATH is left as it was. Throws RuntimeError
/// on failure (disk full, ...).
class AtomicFile {
 public:
  /// `sync_dir`: also fsync the directory at commit(), so that the rename itself survives
  /// a crash of the machine (checkpoints; a killed process never needs it).
  explicit AtomicFile(std::string path, bool sync_dir = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  Sink& out() { return sink_; }
  void commit();

 private:
  void write_all(std::string_view s);
  /// Close and remove the temporary file, throw "cannot write 'PATH'WHAT: strerror(err)".
  [[noreturn]] void fail(std::string_view what, int err);
  std::string path_, tmp_;
  bool sync_dir_ = false;
  int fd_ = -1;
  Sink sink_;
};

/// `path` written atomically with what write(sink) gives, as it is formatted (an AtomicFile
/// committed after `write`).
template <class Write>
void write_atomic_with(const std::string& path, Write&& write, bool sync_dir = false) {
  AtomicFile file(path, sync_dir);
  write(file.out());
  file.commit();
}

/// Write `content` to `path` atomically (an AtomicFile given it whole). Throws RuntimeError on failure (disk full,
/// ...). `sync_dir`: also fsync the directory, so that the rename itself survives a crash of the machine (checkpoints;
/// a killed process never needs it).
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
  void write(std::string_view s);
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

/// Format a double for CSV/JSON: shortest representation that round-trips ("nan", "inf";
/// Sink::num).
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
