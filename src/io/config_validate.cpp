// Validation of config values against the registry (range, choices) and the messages for
// unknown keys and sections, with their "did you mean" suggestions.
#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "io/config_internal.hpp"
#include "io/files.hpp"

namespace wetdem::config {

using detail::section_list;
using detail::unknown_key;

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggest(const Registry& keys, const std::string& key) {
  if (key.size() > 64) return "";  // no key is that long; spare the edit distances
  // a near miss of a whole key ("time.dtt"), or the right name in another section
  // ("time.mu" -> "material.mu"); short words need closer matches ("foo" is no "xlo")
  const auto dot = key.find('.');
  const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
  const std::size_t tol_full = std::max<std::size_t>(1, std::min<std::size_t>(4, key.size() / 4));
  const std::size_t tol_name = std::min<std::size_t>(3, name.size() / 3);
  std::size_t best = 1000;
  std::string out;
  for (const auto& k : keys.keys()) {
    const std::size_t d_full = edit_distance(key, k.key);
    const std::size_t d_name = edit_distance(name, k.key.substr(k.key.find('.') + 1));
    std::size_t d = 1000;
    if (d_full <= tol_full) d = d_full;
    if (d_name <= tol_name) d = std::min(d, d_name + 1);
    if (d < best) {
      best = d;
      out = k.key;
    }
  }
  return out;
}

namespace detail {

/// "unknown key" with a suggestion, or else the keys of its section (or the sections).
InputError unknown_key(const Registry& keys, const std::string& origin, const std::string& key_in) {
  const std::string key = io::shortened(key_in);  // a key of megabytes is neither echoed nor compared whole
  const std::string s = key_in.size() > 200 ? std::string() : suggest(keys, key);
  if (!s.empty()) return InputError(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", origin, key, s));
  const auto dot = key.find('.');
  const std::string sec = dot == std::string::npos ? key : key.substr(0, dot);
  if (dot == std::string::npos || !keys.is_section(sec))
    return InputError(fmt::format("{}: unknown key '{}'; keys are section.name, the sections are {}", origin, key,
                                  section_list(keys)));
  std::string names;
  for (const auto& k : keys.keys())
    if (k.key.compare(0, sec.size() + 1, sec + ".") == 0)
      names += (names.empty() ? "" : ", ") + k.key.substr(sec.size() + 1);
  return InputError(fmt::format("{}: unknown key '{}'; the keys of [{}] are {} (`wetdem config` lists every key)",
                                origin, key, sec, names));
}

}  // namespace detail

void Tree::set(const std::string& key, Value v, const std::string& origin) {
  const KeyDef* k = registry().find(key);
  if (!k) {
    throw unknown_key(registry(), origin, key);
  }
  if (k->type == Type::real || k->type == Type::integer) {
    const double x = k->type == Type::real ? std::get<double>(v) : static_cast<double>(std::get<std::int64_t>(v));
    const bool bad = !std::isfinite(x) || (k->has_lo && (k->lo_open ? !(x > k->lo) : !(x >= k->lo))) ||
                     (k->has_hi && (k->hi_open ? !(x < k->hi) : !(x <= k->hi)));
    if (bad)
      throw InputError(fmt::format("{}: key '{}' = {} is out of range: allowed {}{}", origin, key, value_to_string(v),
                                   allowed(*k), k->unit.empty() ? "" : " (" + k->unit + ")"));
  }
  if (k->type == Type::string && !k->choices.empty()) {
    const auto& s = std::get<std::string>(v);
    if (std::find(k->choices.begin(), k->choices.end(), s) == k->choices.end())
      throw InputError(
          fmt::format("{}: key '{}' = \"{}\" is not allowed: {}", origin, key, io::shortened(s), allowed(*k)));
  }
  values_[key] = {std::move(v), origin};
}

Value Tree::get(const std::string& key) const {
  auto it = values_.find(key);
  if (it != values_.end()) return it->second.value;
  const KeyDef* k = registry().find(key);
  if (!k) throw InputError("internal: unknown config key '" + key + "'");
  return k->def;
}

bool Tree::get_bool(const std::string& key) const {
  return std::get<bool>(get(key));
}
std::int64_t Tree::get_int(const std::string& key) const {
  return std::get<std::int64_t>(get(key));
}
double Tree::get_real(const std::string& key) const {
  Value v = get(key);
  if (std::holds_alternative<std::monostate>(v))
    throw InputError("internal: derived key '" + key + "' read before resolution");
  return std::get<double>(v);
}
std::string Tree::get_string(const std::string& key) const {
  return std::get<std::string>(get(key));
}
std::string Tree::origin(const std::string& key) const {
  auto it = values_.find(key);
  return it == values_.end() ? "default" : it->second.origin;
}

}  // namespace wetdem::config
