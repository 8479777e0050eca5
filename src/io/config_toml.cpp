// Reading TOML configs (files and --set key=value) into a config Tree, with the
// workaround that keeps non-ASCII text away from toml++ where it would misbehave.
#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/error.hpp"
#include "io/config_internal.hpp"
#include "io/files.hpp"

namespace wetdem::config {

using detail::fmt_real;
using detail::section_list;
using detail::suggest_section;
using detail::unknown_key;

namespace {

std::string where(const toml::source_region& src, const std::string& source_name) {
  if (src.begin.line == 0) return source_name;
  return fmt::format("{}:{}", source_name, src.begin.line);
}

/// Where TOML text has a non-ASCII byte outside strings and comments (where TOML 1.0
/// never allows one): 0 if nowhere, else the 1-based line (and `column`). Reliable for a
/// document that is valid TOML once its non-ASCII bytes are masked (see safe_parse).
std::size_t non_ascii_outside_strings(const std::string& t, std::size_t& column) {
  std::size_t line = 1, line_start = 0;
  std::size_t k = 0;
  const std::size_t n = t.size();
  auto starts = [&](std::size_t at, const char* s) { return t.compare(at, std::strlen(s), s) == 0; };
  while (k < n) {
    const char c = t[k];
    if (c == '\n') {
      ++line;
      line_start = ++k;
    } else if (c == '#') {
      while (k < n && t[k] != '\n') ++k;
    } else if (starts(k, "\"\"\"") || starts(k, "'''")) {
      const bool basic = c == '"';
      const char* close = basic ? "\"\"\"" : "'''";
      k += 3;
      while (k < n && !starts(k, close)) {
        if (basic && t[k] == '\\') ++k;  // an escape: the next character cannot close
        if (k < n && t[k] == '\n') {
          ++line;
          line_start = k + 1;
        }
        ++k;
      }
      k += 3;
    } else if (c == '"' || c == '\'') {
      ++k;
      while (k < n && t[k] != c && t[k] != '\n') {
        if (c == '"' && t[k] == '\\' && k + 1 < n && t[k + 1] != '\n') ++k;
        ++k;
      }
      if (k < n && t[k] == c) ++k;
    } else if (static_cast<unsigned char>(c) >= 0x80) {
      column = k - line_start + 1;
      return line;
    } else {
      ++k;
    }
  }
  return 0;
}

/// Offset of the first byte of a 1-based line.
std::size_t line_offset(const std::string& t, std::size_t line) {
  std::size_t off = 0;
  for (std::size_t l = 1; l < line; ++l) off = t.find('\n', off) + 1;
  return off;
}

/// Offset of the first byte that is not part of a valid UTF-8 sequence, or npos.
std::size_t invalid_utf8_at(const std::string& t) {
  for (std::size_t k = 0; k < t.size();) {
    const auto b = static_cast<unsigned char>(t[k]);
    const std::size_t len = b < 0x80 ? 1 : (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : (b >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && k + len <= t.size() && !(len == 2 && b < 0xC2) && b <= 0xF4;
    for (std::size_t q = 1; ok && q < len; ++q) ok = (static_cast<unsigned char>(t[k + q]) & 0xC0) == 0x80;
    if (ok && len >= 3) {
      const auto b1 = static_cast<unsigned char>(t[k + 1]);
      ok = !(b == 0xE0 && b1 < 0xA0) && !(b == 0xED && b1 > 0x9F) &&  // overlong, surrogates
           !(b == 0xF0 && b1 < 0x90) && !(b == 0xF4 && b1 > 0x8F);    // overlong, beyond U+10FFFF
    }
    if (!ok) return k;
    k += len;
  }
  return std::string::npos;
}

/// Not all of toml++ 3.3 can be given a non-ASCII character: it reaches TOML_UNREACHABLE
/// (undefined behaviour; found by tests/fuzz/fuzz_config) when it tests one for whitespace,
/// which it does while scanning a malformed value or key, e.g. `x = 1é` or `v = 0.1z'é'`.
/// Valid TOML has non-ASCII characters only inside strings and comments, where toml++ does
/// not do that. So a text with non-ASCII bytes is first parsed with them masked as 'x'
/// (which finds every syntax error, at the same line and column), then checked for
/// non-ASCII outside strings and comments, and only then parsed as it is.
toml::table safe_parse(const std::string& text, const std::string& source_name) {
  const bool ascii =
      std::none_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; });
  if (!ascii) {
    // invalid UTF-8 first (where toml++ would say so too, had it got that far)
    if (const std::size_t bad = invalid_utf8_at(text); bad != std::string::npos) {
      const std::size_t line =
          1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad), '\n'));
      throw InputError(
          fmt::format("{}:{}:{}: malformed TOML: invalid UTF-8 (byte 0x{:02X}); is this a text file in UTF-8?",
                      source_name, line, bad - line_offset(text, line) + 1, static_cast<unsigned char>(text[bad])));
    }
    std::string masked = text;
    for (char& c : masked)
      if (static_cast<unsigned char>(c) >= 0x80) c = 'x';
    try {
      (void)toml::parse(masked, source_name);
    } catch (const toml::parse_error& e) {
      const std::size_t el = e.source().begin.line, ec = e.source().begin.column;
      std::string what(e.description());
      const std::size_t at = el > 0 && ec > 0 ? line_offset(text, el) + ec - 1 : text.size();
      const auto x = what.find("'x'");
      if (at < text.size() && static_cast<unsigned char>(text[at]) >= 0x80 && x != std::string::npos)
        what.replace(x, 3, "a non-ASCII character");
      throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source_name, el, ec, what));
    }
    std::size_t column = 0;
    if (const std::size_t nl = non_ascii_outside_strings(text, column))
      throw InputError(
          fmt::format("{}:{}:{}: malformed TOML: a non-ASCII character (byte 0x{:02X}) outside a \"string\" or "
                      "a # comment (TOML allows them nowhere else; is this a text file in UTF-8?)",
                      source_name, nl, column, static_cast<unsigned char>(text[line_offset(text, nl) + column - 1])));
  }
  return toml::parse(text, source_name);
}

/// What a TOML value is, for messages: `the string "abc"`, `the number 3`, `an array`.
std::string describe(const toml::node& n) {
  if (auto v = n.value_exact<std::string>()) {
    std::string s = *v;
    if (s.size() > 40) s = s.substr(0, 40) + "...";
    return fmt::format("the string \"{}\"", s);
  }
  if (auto v = n.value_exact<std::int64_t>()) return fmt::format("the whole number {}", *v);
  if (auto v = n.value_exact<double>()) return fmt::format("the number {}", *v);
  if (auto v = n.value_exact<bool>()) return fmt::format("the boolean {}", *v ? "true" : "false");
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table (a [section.subsection] or an inline { ... })";
  return "a date or time";
}

Value from_node(const toml::node& n, const KeyDef& k, const std::string& origin) {
  auto bad_type = [&](const char*) {
    return InputError(fmt::format("{}: key '{}' must be {} (allowed: {}), got {}", origin, k.key, type_name(k.type),
                                  allowed(k), describe(n)));
  };
  switch (k.type) {
    case Type::boolean:
      if (auto v = n.value_exact<bool>()) return *v;
      throw bad_type(n.is_string() ? "a string" : n.is_number() ? "a number" : "another type");
    case Type::integer:
      if (auto v = n.value_exact<std::int64_t>()) return *v;
      if (auto v = n.value_exact<double>()) {
        // 9.2e18 is a whole number too (exactly 9200000000000000000): only beyond int64 is it refused as such
        if (std::isfinite(*v) && *v == std::floor(*v) && std::fabs(*v) < 9.2233720368547e18)
          return static_cast<std::int64_t>(*v);
        if (std::isfinite(*v) && *v == std::floor(*v))
          throw InputError(
              fmt::format("{}: key '{}' = {} is out of range: allowed {}", origin, k.key, fmt_real(*v), allowed(k)));
        throw InputError(fmt::format("{}: key '{}' must be a whole number (allowed: {}), got {}", origin, k.key,
                                     allowed(k), fmt_real(*v)));
      }
      throw bad_type(n.is_string() ? "a string" : n.is_boolean() ? "a boolean" : "another type");
    case Type::real:
      if (auto v = n.value_exact<double>()) return *v;
      if (auto v = n.value_exact<std::int64_t>()) return static_cast<double>(*v);
      throw bad_type(n.is_string() ? "a string" : n.is_boolean() ? "a boolean" : "another type");
    case Type::string:
      if (auto v = n.value_exact<std::string>()) return *v;
      throw bad_type(n.is_number() ? "a number" : n.is_boolean() ? "a boolean" : "another type");
  }
  throw bad_type("?");
}

}  // namespace

void parse_toml(const std::string& text, const std::string& source_name, Tree& tree) {
  toml::table tbl;
  // a UTF-8 byte-order mark (some editors write one) is not part of the document
  const std::string_view body = std::string_view(text).substr(text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0);
  try {
    tbl = safe_parse(std::string(body), source_name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source_name, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (auto&& [sk, sn] : tbl) {
    const std::string sec(sk.str());
    const std::string org = where(sn.source(), source_name);
    if (!sn.is_table()) {
      const std::string s = suggest(tree.registry(), sec);
      if (sn.is_array_of_tables())
        throw InputError(fmt::format("{}: [[{}]] is an array of tables; wetdem sections are plain tables: write [{}]",
                                     org, sec, sec));
      throw InputError(fmt::format("{}: key '{}' is outside any [section]; every key belongs to a section{}", org, sec,
                                   s.empty() ? " such as [time] or [material]"
                                             : fmt::format(" (did you mean '{}', i.e. [{}] {} = ...?)", s,
                                                           s.substr(0, s.find('.')), s.substr(s.find('.') + 1))));
    }
    if (!tree.registry().is_section(sec)) {
      const std::string s = suggest_section(tree.registry(), sec);
      throw InputError(fmt::format("{}: unknown section [{}]{}; the sections are {}", org, sec,
                                   s.empty() ? "" : " (did you mean [" + s + "]?)", section_list(tree.registry())));
    }
    for (auto&& [kk, kn] : *sn.as_table()) {
      const std::string key = sec + "." + std::string(kk.str());
      const std::string o = where(kn.source(), source_name);
      const KeyDef* k = tree.registry().find(key);
      if (!k) {
        throw unknown_key(tree.registry(), o, key);
      }
      tree.set(key, from_node(kn, *k, o), o);
    }
  }
}

void parse_file(const std::string& path, Tree& tree) {
  io::check_input_file(path, "config file", "a TOML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read config file '{}': {}", path, std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  const auto slash = path.find_last_of('/');
  tree.base_dir = slash == std::string::npos ? "." : path.substr(0, slash);
  parse_toml(ss.str(), path, tree);
}

void apply_override(const std::string& assignment, Tree& tree) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(
        fmt::format("--set '{}': expected key=value, e.g. --set material.mu=0.3", io::shortened(assignment)));
  std::string key = assignment.substr(0, eq);
  std::string val = assignment.substr(eq + 1);
  // one key, one line: a line break would smuggle more TOML (a [section], other keys) in
  if (assignment.find_first_of("\n\r") != std::string::npos)
    throw InputError(
        fmt::format("--set '{}': the assignment holds a line break; a --set is one line, one key=value (give "
                    "each key its own --set, or write them in a TOML file)",
                    io::shortened(assignment)));
  auto trim = [](std::string& s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  };
  trim(key);
  trim(val);
  const KeyDef* k = tree.registry().find(key);
  const std::string origin = "--set " + io::shortened(key);
  if (!k) {
    throw unknown_key(tree.registry(), origin, key);
  }
  toml::table t;
  bool parsed = false;
  try {
    t = safe_parse("v = " + val, "--set");
    parsed = true;
  } catch (const toml::parse_error&) {  // no TOML value: maybe a bare word
  } catch (const InputError&) {
  }
  if (!parsed || !t.contains("v")) {
    if (k->type == Type::string) {
      // a bare word; it goes into config.toml (and checkpoints) as a TOML string
      if (invalid_utf8_at(val) != std::string::npos)
        throw InputError(fmt::format("{}: value '{}' is not valid UTF-8", origin, io::shortened(val)));
      tree.set(key, val, origin);
      return;
    }
    throw InputError(fmt::format("{}: value '{}' is not {} (allowed: {})", origin, io::shortened(val),
                                 type_name(k->type), allowed(*k)));
  }
  tree.set(key, from_node(*t.get("v"), *k, origin), origin);
}

}  // namespace wetdem::config
