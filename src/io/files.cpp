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

void write_atomic(const std::string& path, const std::string& content, bool sync_dir) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0)
    throw RuntimeError(fmt::format("cannot write '{}': cannot create '{}': {}", path, tmp, std::strerror(errno)));
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw RuntimeError(fmt::format("cannot write '{}': {}", path, std::strerror(e)));
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw RuntimeError(fmt::format("cannot write '{}' (fsync): {}", path, std::strerror(e)));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw RuntimeError(fmt::format("cannot write '{}' (close): {}", path, std::strerror(e)));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw RuntimeError(fmt::format("cannot write '{}': cannot rename '{}' to it: {}", path, tmp, std::strerror(e)));
  }
  if (sync_dir) sync_parent_dir(path);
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
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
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

void StreamFile::write(const std::string& s) {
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
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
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
