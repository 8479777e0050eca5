#pragma once
// Little binary writer/reader for checkpoints: raw little-endian scalars, vectors with a
// length prefix, strings. The reader checks every length against the bytes left, so a
// truncated or corrupted payload is refused with a message instead of being half-read.
//
// FieldWriter / FieldReader write state as an explicit list of named, typed fields:
//   field:   u8 type tag | string name | value
//   value:   scalar (its bytes), vector (u64 length | elements), string (u64 length | bytes)
// Only scalars (and vectors of scalars) are written: a struct is always written field by
// field, never as its memory. The reader checks every tag and name against what it
// expects, so a file of another layout is refused with the field where it differs.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/files.hpp"

namespace wetdem::io {

class BinWriter {
 public:
  /// A writer that keeps the bytes (data()).
  BinWriter() = default;
  /// A writer that passes the bytes on to `out` (an io::AtomicFile's sink) and into `hash`
  /// as they come, keeping none.
  BinWriter(Sink& out, Fnv1a& hash) : out_(&out), hash_(&hash) {}
  /// A writer that only counts the bytes (size()): the length of a payload to be written
  /// after a header that announces it.
  static BinWriter counter() {
    BinWriter w;
    w.keep_ = false;
    return w;
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void bytes(const void* p, std::size_t n) {
    size_ += n;
    if (out_) {
      hash_->add(p, n);
      out_->bytes(p, n);
    } else if (keep_) {
      buf_.append(static_cast<const char*>(p), n);
    }
  }
  const std::string& data() const { return buf_; }
  /// The bytes written so far (in every mode).
  std::uint64_t size() const { return size_; }

 private:
  std::string buf_;
  Sink* out_ = nullptr;
  Fnv1a* hash_ = nullptr;
  bool keep_ = true;
  std::uint64_t size_ = 0;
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
  void pod(T& v) {
    v = pod<T>();
  }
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
  /// The name of the next field (io::FieldReader layout: a tag, then the name as a
  /// string), read without consuming it; empty when there is none.
  std::string peek_field_name() const {
    if (left_ < 1 + sizeof(std::uint64_t)) return {};
    std::uint64_t n;
    std::memcpy(&n, p_ + 1, sizeof n);
    if (n > left_ - 1 - sizeof n) return {};
    return std::string(p_ + 1 + sizeof n, static_cast<std::size_t>(n));
  }

 private:
  void need(std::size_t n) {
    if (n > left_) fail();
  }
  [[noreturn]] void fail() {
    throw InputError(what_ + ": the data ends early (truncated or corrupted); refusing to load it");
  }
  const char* p_;
  std::size_t left_;
  std::string what_;
};

/// Type tag of a scalar field (enums are written as their underlying type).
template <class T>
constexpr char field_tag() {
  if constexpr (std::is_enum_v<T>) {
    return field_tag<std::underlying_type_t<T>>();
  } else if constexpr (std::is_same_v<T, bool>) {
    return 'b';
  } else if constexpr (std::is_same_v<T, double>) {
    return 'd';
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return 'q';
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return 'Q';
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return 'i';
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return 'I';
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return 'B';
  } else {
    static_assert(sizeof(T) == 0, "checkpoint fields are scalars: write a struct field by field");
    return '?';
  }
}

inline constexpr char kVectorTag = 'v', kStringTag = 's', kSectionTag = 'S';

class FieldWriter {
 public:
  FieldWriter() = default;
  /// Fields written through `w` (a counting or passing-on BinWriter).
  explicit FieldWriter(BinWriter w) : w_(std::move(w)) {}
  /// A named group of the fields that follow (read back with FieldReader::section).
  void section(std::string_view name) { head(kSectionTag, name); }
  template <class T>
  void field(std::string_view name, const T& v) {
    head(field_tag<T>(), name);
    w_.pod(v);
  }
  template <class T>
  void field(std::string_view name, const std::vector<T>& v) {
    head(kVectorTag, name);
    w_.pod(field_tag<T>());
    w_.vec(v);
  }
  void field(std::string_view name, const std::string& v) {
    head(kStringTag, name);
    w_.str(v);
  }
  const std::string& data() const { return w_.data(); }
  BinWriter& raw() { return w_; }

 private:
  void head(char tag, std::string_view name) {
    w_.pod(tag);
    w_.str(std::string(name));
  }
  BinWriter w_;
};

class FieldReader {
 public:
  /// `what` names the source in messages ("checkpoint 'run/checkpoint.bin'").
  FieldReader(BinReader& r, std::string what) : r_(r), what_(std::move(what)) {}
  void section(std::string_view name) { head(kSectionTag, name); }
  template <class T>
  void field(std::string_view name, T& v) {
    head(field_tag<T>(), name);
    if constexpr (std::is_same_v<T, bool>) {
      const auto b = r_.pod<std::uint8_t>();
      if (b > 1) bad(name, "is not a boolean");
      v = b != 0;
    } else {
      r_.pod(v);
    }
  }
  template <class T>
  void field(std::string_view name, std::vector<T>& v) {
    head(kVectorTag, name);
    if (r_.pod<char>() != field_tag<T>()) bad(name, "has another element type");
    r_.vec(v);
  }
  void field(std::string_view name, std::string& v) {
    head(kStringTag, name);
    v = r_.str();
  }
  /// Whether the next field (or section) is `name`, reading nothing: for the fields that
  /// only some runs write (an output that is on).
  bool next_is(std::string_view name) const { return r_.peek_field_name() == name; }
  template <class T>
  T get(std::string_view name) {
    T v{};
    field(name, v);
    return v;
  }
  BinReader& raw() { return r_; }
  [[noreturn]] void bad(std::string_view name, std::string_view why) const {
    throw InputError(what_ + ": field '" + std::string(name) + "' " + std::string(why) +
                     " (corrupted, or written by another layout); refusing to load it");
  }

 private:
  void head(char tag, std::string_view name) {
    const char t = r_.pod<char>();
    const std::string n = r_.str();
    if (n != name) bad(name, "expected here, found '" + n + "'");
    if (t != tag) bad(name, "has another type");
  }
  BinReader& r_;
  std::string what_;
};

/// A field list written once for both directions (`template <class A, class S> void
/// fields(A& a, S& s)`, S const when saving) tells the reader's extra steps (checks of what
/// was read, state derived from it) apart with `if constexpr (io::reads<A>)`.
template <class A>
inline constexpr bool reads = std::is_same_v<A, FieldReader>;

}  // namespace wetdem::io
