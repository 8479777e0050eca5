#include "io/files.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace wetdem::io {

namespace fs = std::filesystem;

namespace {

/// fsync the directory holding `path`, so that a rename survives a crash of the machine.
void sync_parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: some file systems refuse fsync on directories
  ::close(fd);
}

}  // namespace

void Sink::put(std::string_view s) {
  if (to_ && s.size() >= kDrain) {
    drain();
    to_(s);
    return;
  }
  buf_.append(s.data(), s.data() + s.size());
  room();
}

void Sink::num(double v) {
  if (std::isnan(v))
    put(std::string_view("nan"));
  else if (std::isinf(v))
    put(std::string_view(v > 0 ? "inf" : "-inf"));
  else
    print("{}", v);
}

void Sink::drain() {
  if (!to_ || buf_.size() == 0) return;
  to_(std::string_view(buf_.data(), buf_.size()));
  buf_.clear();
}

AtomicFile::AtomicFile(std::string path, bool sync_dir)
    : path_(std::move(path)),
      tmp_(path_ + ".tmp." + std::to_string(::getpid())),
      sync_dir_(sync_dir),
      sink_([this](std::string_view s) { write_all(s); }) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0)
    throw RuntimeError(fmt::format("cannot write '{}': cannot create '{}': {}", path_, tmp_, std::strerror(errno)));
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::fail(std::string_view what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw RuntimeError(fmt::format("cannot write '{}'{}: {}", path_, what, std::strerror(err)));
}

void AtomicFile::write_all(std::string_view s) {
  if (fd_ < 0) throw RuntimeError(fmt::format("internal: '{}' written after it was committed", path_));
  const char* p = s.data();
  std::size_t left = s.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      fail("", errno);
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
}

void AtomicFile::commit() {
  sink_.drain();
  if (::fsync(fd_) != 0 && errno != EINVAL) fail(" (fsync)", errno);
  const int fd = fd_;
  fd_ = -1;  // closed below, whatever close() says
  if (::close(fd) != 0) fail(" (close)", errno);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    fail(fmt::format(": cannot rename '{}' to it", tmp_), e);
  }
  if (sync_dir_) sync_parent_dir(path_);
}

void write_atomic(const std::string& path, const std::string& content, bool sync_dir) {
  AtomicFile f(path, sync_dir);
  f.out().put(content);
  f.commit();
}

void remove_stale_temporaries(const std::string& dir, bool (*ours)(const std::string& name)) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return;
  std::vector<fs::path> stale;
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const std::string n = it->path().filename().string();
    const auto pos = n.rfind(".tmp.");
    if (pos == std::string::npos || pos == 0 || pos + 5 >= n.size()) continue;
    if (n.find_first_not_of("0123456789", pos + 5) != std::string::npos) continue;
    if (!ours(n.substr(0, pos))) continue;
    stale.push_back(it->path());
  }
  for (const auto& p : stale) fs::remove(p, ec);
}

void make_dirs(const std::string& path) {
  if (path.empty()) throw InputError("output directory: the path is empty");
  // remember the first ancestor that does not exist yet, to remove what we made if a
  // later level fails: a refused output directory leaves nothing behind
  std::error_code ec;
  fs::path first_new;
  for (fs::path q = fs::path(path).lexically_normal(); !q.empty() && q != q.root_path(); q = q.parent_path()) {
    if (fs::exists(fs::symlink_status(q, ec))) break;
    first_new = q;
    if (q == q.parent_path()) break;
  }
  ec.clear();
  fs::create_directories(path, ec);
  if (!ec && !fs::is_directory(path)) ec = std::make_error_code(std::errc::not_a_directory);
  if (ec) {
    std::error_code ec2;
    if (!first_new.empty()) fs::remove_all(first_new, ec2);
    throw InputError(
        fmt::format("output directory '{}' cannot be created: {}; choose another --out", path, ec.message()));
  }
  if (::access(path.c_str(), W_OK) != 0) {
    const int e = errno;
    throw InputError(
        fmt::format("output directory '{}' is not writable: {}; choose another --out", path, std::strerror(e)));
  }
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

std::string shortened(const std::string& s, std::size_t max) {
  if (s.size() <= max) return s;
  std::size_t cut = max / 2;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return fmt::format("{}… ({} characters)", s.substr(0, cut), s.size());
}

void check_input_file(const std::string& path, const std::string& what, const char* kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENAMETOOLONG)
      throw InputError(fmt::format("{} '{}': the path is too long for the system ({} characters; {}); give {}", what,
                                   shortened(path), path.size(), std::strerror(e), kind));
    if (e == ENOENT) return;  // the caller's own read says so, in its words
    throw InputError(fmt::format("cannot read {} '{}': {}", what, shortened(path), std::strerror(e)));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(fmt::format("{} '{}' is a directory, not {}", what, shortened(path), kind));
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode))
    throw InputError(fmt::format("{} '{}' is a device, not {}", what, shortened(path), kind));
  if (!S_ISREG(st.st_mode))
    throw InputError(fmt::format("{} '{}' is {}, not a regular file: give {} (reading it could block forever)", what,
                                 shortened(path), S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)" : "a socket", kind));
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read '{}'", path));
  // a regular file is read into a string of its size at once (a large pack's file through
  // a growing stream buffer was copied twice); a file that changes meanwhile, or one that
  // has no size (a pipe), is read to its end as it is
  std::string s;
  std::error_code ec;
  const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    s.resize(static_cast<std::size_t>(size));
    in.read(s.data(), static_cast<std::streamsize>(s.size()));
    s.resize(static_cast<std::size_t>(in.gcount()));
    if (in.gcount() < static_cast<std::streamsize>(size)) return s;
  }
  in.clear();
  std::stringstream rest;
  rest << in.rdbuf();
  s += rest.str();  // empty when the file was read whole
  return s;
}

StreamFile::~StreamFile() {
  if (f_) std::fclose(f_);
}

void StreamFile::open(const std::string& path, std::uint64_t offset) {
  path_ = path;
  const std::string part = path + ".partial";
  if (offset == 0) {
    f_ = std::fopen(part.c_str(), "wb");
  } else {
    std::error_code ec;
    // a run killed while it renamed its finished streams resumes from its final checkpoint:
    // take the finished file back
    if (!fs::exists(part, ec) && fs::is_regular_file(path, ec)) fs::rename(path, part, ec);
    ec.clear();
    const auto size = fs::file_size(part, ec);
    if (ec || size < offset)
      throw RuntimeError(
          fmt::format("cannot resume '{}': it is missing or shorter ({} bytes) than the checkpoint says ({})", part,
                      ec ? 0 : size, offset));
    fs::resize_file(part, offset, ec);
    if (ec) throw RuntimeError(fmt::format("cannot truncate '{}': {}", part, ec.message()));
    f_ = std::fopen(part.c_str(), "ab");
  }
  if (!f_) throw RuntimeError(fmt::format("cannot write '{}': cannot open it: {}", part, std::strerror(errno)));
  offset_ = offset;
}

void StreamFile::write(std::string_view s) {
  if (!f_) throw RuntimeError(fmt::format("internal: '{}.partial' written before it was opened", path_));
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size())
    throw RuntimeError(fmt::format("cannot write '{}.partial': {}", path_, std::strerror(errno)));
  offset_ += s.size();
}

void StreamFile::flush() {
  if (!f_) return;
  if (std::fflush(f_) != 0)
    throw RuntimeError(fmt::format("cannot write '{}.partial': {}", path_, std::strerror(errno)));
  if (::fsync(::fileno(f_)) != 0 && errno != EINVAL && errno != EROFS)
    throw RuntimeError(fmt::format("cannot write '{}.partial' (fsync): {}", path_, std::strerror(errno)));
}

void StreamFile::finish() {
  if (!f_) return;
  flush();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) throw RuntimeError(fmt::format("cannot write '{}.partial' (close): {}", path_, std::strerror(errno)));
  const std::string part = path_ + ".partial";
  if (::rename(part.c_str(), path_.c_str()) != 0)
    throw RuntimeError(fmt::format("cannot rename '{}' to '{}': {}", part, path_, std::strerror(errno)));
  sync_parent_dir(path_);
}

std::string num(double v) {
  return text_of([&](Sink& s) { s.num(v); });
}

CsvRow& CsvRow::add(double v) {
  sep();
  line_ += num(v);
  return *this;
}
CsvRow& CsvRow::add(std::int64_t v) {
  sep();
  line_ += std::to_string(v);
  return *this;
}
CsvRow& CsvRow::add(const std::string& s) {
  sep();
  line_ += s;
  return *this;
}

std::string csv_header(const std::vector<std::string>& cols) {
  std::string s;
  for (std::size_t k = 0; k < cols.size(); ++k) s += (k ? "," : "") + cols[k];
  return s + "\n";
}

}  // namespace wetdem::io
