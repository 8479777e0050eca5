#pragma once
// Configuration: a registry of every key (type, default, allowed range, unit, meaning),
// a tree of the values the user set (TOML file, then --set overrides), and the
// rendering of the fully resolved config with comments (`wetdem config`, and
// OUT/config.toml of every run).
//
// The keys of the common sections are io's own (config_registry.cpp); those of a scenario
// come with its type from the layer above (KeyBlock), which builds the Registry once
// (wetdem::config_registry(), scenario/scenario.hpp) and hands it to every Tree: io never
// calls upwards. Unknown keys, wrong types and out-of-range values are InputErrors naming
// the key, the value, where it was given and what is allowed; the CLI turns them into
// exit code 2.
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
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
  Value def;  ///< monostate: derived from other keys (see `derived`)
  double lo = 0, hi = 0;
  bool has_lo = false, has_hi = false, lo_open = false, hi_open = false;
  std::vector<std::string> choices;  ///< allowed strings (empty: any)
  std::string unit;
  std::string doc;
  std::string derived;  ///< how a monostate default is derived
};

/// Making KeyDefs: io's keys and the key lists of the scenario types.
namespace key {
inline constexpr double inf = std::numeric_limits<double>::infinity();
/// A number in [lo, hi] (a bound open when its flag says so; ±inf: no bound).
KeyDef real(std::string key, double def, double lo, double hi, bool lo_open, bool hi_open, std::string unit,
            std::string doc);
/// A number whose default is derived from other keys (`derived` says how).
KeyDef real_derived(std::string key, double lo, double hi, bool lo_open, bool hi_open, std::string unit,
                    std::string doc, std::string derived);
KeyDef integer(std::string key, std::int64_t def, double lo, double hi, std::string unit, std::string doc);
KeyDef boolean(std::string key, bool def, std::string doc);
/// A yes/no whose default is derived (`derived` says how; resolve() sets it).
KeyDef boolean_derived(std::string key, std::string doc, std::string derived);
/// A string, one of `choices` (empty: any).
KeyDef string(std::string key, std::string def, std::vector<std::string> choices, std::string doc);
}  // namespace key

/// Keys that a layer above io brings (a scenario type: sections of its own), and where
/// they go in the order of the registry: just before the section `before`, one of io's
/// or of a block added before this one.
struct KeyBlock {
  std::string before;
  std::vector<KeyDef> keys;
};

/// A choice of scenario.type: a registered scenario type.
struct TypeChoice {
  std::string name;
  std::string doc;  ///< what it simulates, for the key's doc ("the paper's shear cell")
};

/// Every key of a config, in the order `wetdem config` prints them: io's own (the common
/// sections) with the blocks of keys added, scenario.type's choices the given types (the
/// first is its default).
class Registry {
 public:
  /// Throws RuntimeError for a key given twice, a block with a key in a section that
  /// exists already, or a `before` that is no section.
  Registry(const std::vector<TypeChoice>& scenario_types, const std::vector<KeyBlock>& blocks);
  const std::vector<KeyDef>& keys() const { return keys_; }
  /// The key's definition (nullptr: no such key).
  const KeyDef* find(const std::string& key) const;
  /// The sections, in order ("scenario", "particles", ...).
  const std::vector<std::string>& sections() const { return sections_; }
  bool is_section(const std::string& s) const;

 private:
  std::vector<KeyDef> keys_;
  std::vector<std::string> sections_;
  std::map<std::string, std::size_t> index_;
};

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
  /// A tree without keys, to be assigned to (any other use throws RuntimeError).
  Tree() = default;
  /// An empty tree over these keys (wetdem::config_tree() makes one over every key).
  explicit Tree(std::shared_ptr<const Registry> keys) : keys_(std::move(keys)) {}
  /// The keys it takes (RuntimeError for a tree made without).
  const Registry& registry() const;
  const std::shared_ptr<const Registry>& keys() const { return keys_; }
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
  std::shared_ptr<const Registry> keys_;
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
std::string reference_markdown(const Registry& keys);

/// Edit distance suggestion for an unknown key ("did you mean ...").
std::string suggest(const Registry& keys, const std::string& key);

/// Levenshtein distance (the "did you mean" hints of config and sweep files).
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace wetdem::config
