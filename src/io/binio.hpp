#pragma once
// Little binary writer/reader for checkpoints: raw little-endian PODs, vectors with a
// length prefix, strings. The reader checks every length against the bytes left, so a
// truncated or corrupted payload is refused with a message instead of being half-read.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace wetdem::io {

class BinWriter {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    buf_.append(s);
  }
  const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class BinReader {
 public:
  BinReader(const char* data, std::size_t size, std::string what) : p_(data), left_(size), what_(std::move(what)) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    left_ -= sizeof(T);
    return v;
  }
  template <class T>
  void pod(T& v) { v = pod<T>(); }
  template <class T>
  void vec(std::vector<T>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > left_ / (sizeof(T) ? sizeof(T) : 1)) fail();
    v.resize(static_cast<std::size_t>(n));
    if (n) {
      std::memcpy(v.data(), p_, static_cast<std::size_t>(n) * sizeof(T));
      p_ += n * sizeof(T);
      left_ -= static_cast<std::size_t>(n) * sizeof(T);
    }
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > left_) fail();
    std::string s(p_, static_cast<std::size_t>(n));
    p_ += n;
    left_ -= static_cast<std::size_t>(n);
    return s;
  }
  std::size_t left() const { return left_; }

 private:
  void need(std::size_t n) {
    if (n > left_) fail();
  }
  [[noreturn]] void fail() { throw InputError(what_ + ": the data ends early (truncated or corrupted); refusing to load it"); }
  const char* p_;
  std::size_t left_;
  std::string what_;
};

}  // namespace wetdem::io
