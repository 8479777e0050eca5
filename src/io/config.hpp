#pragma once
// Configuration: a registry of every key (type, default, allowed range, unit, meaning),
// a tree of the values the user set (TOML file, then --set overrides), and the
// rendering of the fully resolved config with comments (`wetdem config`, and
// OUT/config.toml of every run).
//
// Keys map one-to-one onto SimConfig fields (sim/sim_config.hpp). Unknown keys, wrong
// types and out-of-range values are InputErrors naming the key, the value, where it was
// given and what is allowed; the CLI turns them into exit code 2.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace wetdem::config {

enum class Type { boolean, integer, real, string };

using Value = std::variant<std::monostate, bool, std::int64_t, double, std::string>;

struct KeyDef {
  std::string key;  ///< "section.name"
  Type type = Type::real;
  Value def;        ///< monostate: derived from other keys (see `derived`)
  double lo = 0, hi = 0;
  bool has_lo = false, has_hi = false, lo_open = false, hi_open = false;
  std::vector<std::string> choices;  ///< allowed strings (empty: any)
  std::string unit;
  std::string doc;
  std::string derived;  ///< how a monostate default is derived
};

/// All keys, in the order `wetdem config` prints them.
const std::vector<KeyDef>& registry();
const KeyDef* find_key(const std::string& key);

/// Describe the allowed range of a key, e.g. "(0, 1]" or "one of willett, lian".
std::string allowed(const KeyDef& k);
std::string value_to_string(const Value& v);
std::string type_name(Type t);

struct SetValue {
  Value value;
  std::string origin;  ///< "file.toml:12" or "--set"
};

class Tree {
 public:
  /// Validate and set. Throws InputError.
  void set(const std::string& key, Value v, const std::string& origin);
  bool is_set(const std::string& key) const { return values_.count(key) != 0; }
  /// The set value, else the registry default (monostate when derived).
  Value get(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  std::int64_t get_int(const std::string& key) const;
  double get_real(const std::string& key) const;
  std::string get_string(const std::string& key) const;
  std::string origin(const std::string& key) const;
  const std::map<std::string, SetValue>& values() const { return values_; }
  /// Directory that relative file paths are resolved against.
  std::string base_dir = ".";

 private:
  std::map<std::string, SetValue> values_;
};

/// Parse TOML text (source_name for messages) into tree (values are validated).
void parse_toml(const std::string& text, const std::string& source_name, Tree& tree);
void parse_file(const std::string& path, Tree& tree);
/// Apply "key=value" (value parsed as a TOML value; a bare word is taken as a string).
void apply_override(const std::string& assignment, Tree& tree);

/// Extra resolved values to print (derived defaults and quantities) with a note.
struct Resolved {
  std::map<std::string, std::pair<Value, std::string>> derived;  ///< key -> (value, why)
  std::vector<std::pair<std::string, std::string>> info;         ///< comment lines at the end
};

/// Render the fully resolved config as TOML with a comment per key.
std::string render(const Tree& tree, const Resolved& resolved);

/// The config reference as a Markdown table (docs/config.md is generated from it).
std::string reference_markdown();

/// Edit distance suggestion for an unknown key ("did you mean ...").
std::string suggest(const std::string& key);

/// Levenshtein distance (the "did you mean" hints of config and sweep files).
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace wetdem::config
