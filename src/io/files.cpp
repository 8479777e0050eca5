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

void write_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw RuntimeError(fmt::format("cannot create '{}': {}", tmp, std::strerror(errno)));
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
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw RuntimeError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, std::strerror(e)));
  }
}

void make_dirs(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw InputError(fmt::format("output directory '{}' cannot be created: {}", path, ec.message()));
  if (::access(path.c_str(), W_OK) != 0)
    throw InputError(fmt::format("output directory '{}' is not writable: {}", path, std::strerror(errno)));
}

bool file_exists(const std::string& path) { return fs::exists(path); }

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
    const auto size = fs::file_size(part, ec);
    if (ec || size < offset)
      throw RuntimeError(fmt::format("cannot resume '{}': it is missing or shorter ({} bytes) than the checkpoint says ({})",
                                     part, ec ? 0 : size, offset));
    fs::resize_file(part, offset, ec);
    if (ec) throw RuntimeError(fmt::format("cannot truncate '{}': {}", part, ec.message()));
    f_ = std::fopen(part.c_str(), "ab");
  }
  if (!f_) throw RuntimeError(fmt::format("cannot open '{}': {}", part, std::strerror(errno)));
  offset_ = offset;
}

void StreamFile::write(const std::string& s) {
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size())
    throw RuntimeError(fmt::format("cannot write '{}.partial': {}", path_, std::strerror(errno)));
  offset_ += s.size();
}

void StreamFile::flush() {
  if (!f_) return;
  if (std::fflush(f_) != 0) throw RuntimeError(fmt::format("cannot write '{}.partial': {}", path_, std::strerror(errno)));
  ::fsync(::fileno(f_));
}

void StreamFile::finish() {
  if (!f_) return;
  flush();
  std::fclose(f_);
  f_ = nullptr;
  const std::string part = path_ + ".partial";
  if (::rename(part.c_str(), path_.c_str()) != 0)
    throw RuntimeError(fmt::format("cannot rename '{}' to '{}': {}", part, path_, std::strerror(errno)));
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

std::string Json::quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", static_cast<int>(c));
        else o += c;
    }
  }
  return o + "\"";
}

void Json::prefix(const std::string& key) {
  if (!first_.back()) out_ += ",";
  first_.back() = false;
  if (depth_ > 0) out_ += "\n" + std::string(static_cast<std::size_t>(2 * depth_), ' ');
  if (!key.empty()) out_ += quote(key) + ": ";
}

Json& Json::begin_object(const std::string& key) {
  prefix(key);
  out_ += "{";
  first_.push_back(true);
  ++depth_;
  return *this;
}
Json& Json::end_object() {
  --depth_;
  const bool empty = first_.back();
  first_.pop_back();
  if (!empty) out_ += "\n" + std::string(static_cast<std::size_t>(2 * depth_), ' ');
  out_ += "}";
  return *this;
}
Json& Json::begin_array(const std::string& key) {
  prefix(key);
  out_ += "[";
  first_.push_back(true);
  ++depth_;
  return *this;
}
Json& Json::end_array() {
  --depth_;
  const bool empty = first_.back();
  first_.pop_back();
  if (!empty) out_ += "\n" + std::string(static_cast<std::size_t>(2 * depth_), ' ');
  out_ += "]";
  return *this;
}
Json& Json::kv(const std::string& key, double v) {
  prefix(key);
  out_ += std::isfinite(v) ? num(v) : "null";
  return *this;
}
Json& Json::kv(const std::string& key, std::int64_t v) {
  prefix(key);
  out_ += std::to_string(v);
  return *this;
}
Json& Json::kv(const std::string& key, bool v) {
  prefix(key);
  out_ += v ? "true" : "false";
  return *this;
}
Json& Json::kv(const std::string& key, const std::string& v) {
  prefix(key);
  out_ += quote(v);
  return *this;
}
Json& Json::value(double v) {
  prefix("");
  out_ += std::isfinite(v) ? num(v) : "null";
  return *this;
}
Json& Json::value(const std::string& v) {
  prefix("");
  out_ += quote(v);
  return *this;
}

}  // namespace wetdem::io
