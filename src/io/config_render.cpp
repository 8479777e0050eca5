// Rendering configs: values as TOML text, the fully resolved config with a comment per
// key (`wetdem config`, OUT/config.toml), and the Markdown reference (docs/config.md).
#include "io/config.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/config_internal.hpp"

namespace wetdem::config {

namespace detail {

std::string fmt_real(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return fmt::format("{:.1f}", v);
  return fmt::format("{}", v);  // shortest round-trip representation
}

}  // namespace detail

std::string value_to_string(const Value& v) {
  if (std::holds_alternative<bool>(v)) return std::get<bool>(v) ? "true" : "false";
  if (std::holds_alternative<std::int64_t>(v)) return fmt::format("{}", std::get<std::int64_t>(v));
  if (std::holds_alternative<double>(v)) return detail::fmt_real(std::get<double>(v));
  if (std::holds_alternative<std::string>(v)) {
    // a TOML basic string: quote, backslash and control characters (but tab) escaped, so
    // that the rendered config parses back (a checkpoint resumes from it)
    std::string out = "\"";
    for (char c : std::get<std::string>(v)) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (c == '\n') {
        out += "\\n";
      } else if ((u < 0x20 && c != '\t') || u == 0x7f) {
        out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
      } else {
        out += c;
      }
    }
    return out + "\"";
  }
  return "(derived)";
}

std::string render(const Tree& tree, const Resolved& resolved) {
  std::string out;
  out += "# wetdem resolved configuration: every key with its value.\n";
  out += "# Each comment says where the value came from (default, file:line, --set), its unit and allowed range.\n";
  std::string section;
  for (const auto& k : tree.registry().keys()) {
    const std::string sec = k.key.substr(0, k.key.find('.'));
    const std::string name = k.key.substr(k.key.find('.') + 1);
    if (sec != section) {
      out += "\n[" + sec + "]\n";
      section = sec;
    }
    Value v = tree.get(k.key);
    std::string origin = tree.origin(k.key);
    if (std::holds_alternative<std::monostate>(v)) {
      auto it = resolved.derived.find(k.key);
      if (it != resolved.derived.end()) {
        v = it->second.first;
        origin = "derived: " + it->second.second;
      }
    }
    out += fmt::format("# {}\n", k.doc);
    for (char& ch : origin)  // a file name is user text: keep the comment on one line
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    out += fmt::format("#   [{}{}allowed {}]\n", origin, k.unit.empty() ? "; " : "; unit " + k.unit + "; ", allowed(k));
    out += fmt::format("{} = {}\n", name, value_to_string(v));
  }
  if (!resolved.info.empty()) {
    out += "\n# Derived quantities (not keys; for the record):\n";
    for (const auto& [name, val] : resolved.info) out += fmt::format("#   {} = {}\n", name, val);
  }
  return out;
}

std::string reference_markdown(const Registry& keys) {
  std::string out;
  std::string section;
  auto esc = [](std::string t) {
    std::string o;
    for (char c : t) o += (c == '|') ? std::string("\\|") : std::string(1, c);
    return o;
  };
  for (const auto& k : keys.keys()) {
    const std::string sec = k.key.substr(0, k.key.find('.'));
    if (sec != section) {
      out += "\n### [" + sec + "]\n\n| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
      section = sec;
    }
    const std::string def =
        std::holds_alternative<std::monostate>(k.def) ? "derived: " + k.derived : value_to_string(k.def);
    std::string type = k.type == Type::boolean   ? "bool"
                       : k.type == Type::integer ? "integer"
                       : k.type == Type::real    ? "number"
                                                 : "string";
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.key, type, esc(def), esc(k.unit), esc(allowed(k)),
                       esc(k.doc));
  }
  return out;
}

}  // namespace wetdem::config
